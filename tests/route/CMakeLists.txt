stem_add_test(route)
