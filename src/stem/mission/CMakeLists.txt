stem_add_module(mission DEPS stem::planner stem::sim)
