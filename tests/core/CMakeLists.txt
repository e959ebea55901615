stem_add_test(core)
