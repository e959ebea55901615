// Fuzz target: YAML scene files (stem::sim::parseSceneYaml), then the default episode settings.

#include "fuzz_util.h"
#include "stem/sim/scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // `generator:` builds a whole built-in scene from (type, seed): seconds of legitimate work that
  // does not depend on the rest of the file (tests/sim/builtin_scenes_test.cpp covers it).
  if (stem::fuzz::asText(data, size).find("generator") != std::string_view::npos) return 0;
  stem::fuzz::expectParsesOrError([&] {
    // Relative includes and meshes resolve in the (empty) scratch directory.
    stem::sim::Scene scene = stem::sim::parseSceneYaml(std::string(stem::fuzz::asText(data, size)),
                                                       "fuzz.yaml", stem::fuzz::scratchDirectory());
    stem::sim::setDefaultEpisode(scene);
  });
  return 0;
}
