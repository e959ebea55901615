stem_add_module(planner DEPS stem::map stem::perception stem::frontier stem::gain stem::route stem::motion stem::semantics)
