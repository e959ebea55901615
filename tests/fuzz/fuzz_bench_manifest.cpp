// Fuzz target: bench manifests (manifest.json of a `stem bench` directory,
// stem::app::bench::parseManifest), then the episode list of the accepted configuration.

#include "bench_runner.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace bench = stem::app::bench;
  stem::fuzz::expectParsesOrError([&] {
    const nlohmann::json manifest =
        bench::parseManifest(std::string(stem::fuzz::asText(data, size)), "manifest.json");
    bench::episodeList(bench::BenchConfig::fromJson(manifest.at("config")));
  });
  return 0;
}
