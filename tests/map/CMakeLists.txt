stem_add_test(map)
