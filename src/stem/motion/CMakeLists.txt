stem_add_module(motion DEPS stem::core stem::map)
