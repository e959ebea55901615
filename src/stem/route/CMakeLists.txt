stem_add_module(route DEPS stem::core stem::map)
