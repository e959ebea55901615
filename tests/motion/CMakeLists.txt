stem_add_test(motion)
