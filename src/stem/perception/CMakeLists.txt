stem_add_module(perception DEPS stem::map PRIVATE_DEPS nanoflann::nanoflann)
