stem_add_module(gain DEPS stem::core stem::map stem::frontier)
