stem_add_test(semantics)
