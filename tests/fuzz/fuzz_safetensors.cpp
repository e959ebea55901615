// Fuzz target: safetensors files (stem::semantics::SafetensorsFile::parse, then every supported
// tensor). An accepted tensor holds exactly prod(shape) values.

#include <cstdint>
#include <vector>

#include "fuzz_util.h"
#include "stem/semantics/safetensors.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stem::fuzz::expectParsesOrError([&] {
    const auto file = stem::semantics::SafetensorsFile::parse(
        std::vector<std::uint8_t>(data, data + size), "fuzz");
    for (const auto& [name, entry] : file.entries()) {
      if (entry.dtype == stem::semantics::SafetensorsDtype::kOther) continue;
      const stem::semantics::FloatTensor t = file.tensor(name, entry.shape);
      std::uint64_t numel = 1;
      for (const auto d : t.shape) numel *= static_cast<std::uint64_t>(d);
      if (numel != t.values.size()) {
        std::fprintf(stderr, "fuzz: tensor %s has %zu values for shape %s\n", name.c_str(),
                     t.values.size(), stem::semantics::shapeToString(t.shape).c_str());
        std::abort();
      }
    }
  });
  return 0;
}
