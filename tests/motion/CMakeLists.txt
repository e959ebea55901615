stem_add_test(motion DEPS stem::sim)
