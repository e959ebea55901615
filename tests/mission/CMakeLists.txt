stem_add_test(mission)
