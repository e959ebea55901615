// Fuzz target: TSPLIB instances (stem::route::parseTsplib): the costs of an accepted instance are
// finite and >= 0 off the diagonal, with a zero diagonal.

#include <cmath>

#include "fuzz_util.h"
#include "stem/route/tsplib.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stem::fuzz::expectParsesOrError([&] {
    const auto instance = stem::route::parseTsplib(stem::fuzz::asText(data, size), "fuzz.tsp");
    const auto& c = instance.costs;
    for (int i = 0; i < c.size(); ++i) {
      for (int j = 0; j < c.size(); ++j) {
        const double v = c(i, j);
        if (!std::isfinite(v) || (i == j ? v != 0.0 : v < 0.0)) {
          std::fprintf(stderr, "fuzz: accepted TSPLIB instance has cost(%d, %d) = %g\n", i, j, v);
          std::abort();
        }
      }
    }
  });
  return 0;
}
