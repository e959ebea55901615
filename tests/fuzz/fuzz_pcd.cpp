// Fuzz target: PCD point clouds (stem::sim::loadPcdScene, which reads them with loadPcdPoints).

#include "fuzz_util.h"
#include "stem/sim/pcd_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stem::fuzz::writeScratchFile("cloud.pcd", data, size);
  stem::fuzz::expectParsesOrError([&] { stem::sim::loadPcdScene(path, 0.1); });
  return 0;
}
