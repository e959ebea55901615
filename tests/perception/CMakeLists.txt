stem_add_test(perception)
