stem_add_test(gain DEPS stem::map stem::frontier)
