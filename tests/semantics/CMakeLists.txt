stem_add_test(semantics DEPS nlohmann_json::nlohmann_json)
