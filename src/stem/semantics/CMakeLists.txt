stem_add_module(semantics DEPS stem::core PRIVATE_DEPS nlohmann_json::nlohmann_json)
