stem_add_module(map DEPS stem::core)
