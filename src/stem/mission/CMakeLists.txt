stem_add_module(mission DEPS stem::planner stem::sim PRIVATE_DEPS nlohmann_json::nlohmann_json)
