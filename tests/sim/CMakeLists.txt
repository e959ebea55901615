stem_add_test(sim)
