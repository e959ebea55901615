// Fuzz target: SDF worlds and models through sdformat (stem::sim::loadSdfString).

#include "fuzz_util.h"
#include "stem/sim/sdf_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stem::fuzz::expectParsesOrError([&] {
    stem::sim::loadSdfString(std::string(stem::fuzz::asText(data, size)), "fuzz.sdf",
                             stem::fuzz::scratchDirectory());
  });
  return 0;
}
