// Fuzz target: method configs (stem::planner::loadMethod of a YAML file, with the per_scene
// overrides of scene "cave"), which also validates the result.

#include "fuzz_util.h"
#include "stem/planner/planner_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stem::fuzz::writeScratchFile("method.yaml", data, size);
  stem::fuzz::expectParsesOrError([&] { stem::planner::loadMethod(path, "cave"); });
  return 0;
}
