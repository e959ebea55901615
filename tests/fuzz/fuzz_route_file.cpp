// Fuzz target: stem route files (TSPLIB EXPLICIT FULL_MATRIX with real values and a
// NODE_WEIGHT_SECTION). An accepted file must survive formatRouteFile -> parseTsplib exactly.

#include <optional>

#include "fuzz_util.h"
#include "stem/route/tsplib.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::optional<stem::route::TsplibInstance> instance;
  stem::fuzz::expectParsesOrError(
      [&] { instance = stem::route::parseTsplib(stem::fuzz::asText(data, size), "fuzz.route"); });
  if (!instance) return 0;
  // Not guarded: writing and re-reading an accepted instance must not throw.
  const std::string text =
      stem::route::formatRouteFile(instance->name, instance->costs, instance->weights);
  const auto again = stem::route::parseTsplib(text, "formatted route file");
  if (again.costs.data() != instance->costs.data() || again.weights != instance->weights) {
    std::fprintf(stderr, "fuzz: route file round trip changed the instance\n");
    std::abort();
  }
  return 0;
}
