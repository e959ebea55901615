stem_add_test(frontier DEPS stem::sim)
