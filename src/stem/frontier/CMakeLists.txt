stem_add_module(frontier DEPS stem::core stem::map)
