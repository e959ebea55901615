#include "stem/sim/scene_generators.h"

#include <algorithm>
#include <array>

#include "stem/core/error.h"
#include "stem/core/paths.h"
#include "stem/sim/scene_loader.h"

namespace stem::sim {

namespace {

/// One built-in scene or procedural family.
struct Generator {
  const char* name;
  bool seeded;   ///< a family: "<name>[:SEED]"
  bool in_yaml;  ///< usable as a YAML scene's `generator: {type, seed}`
  Scene (*build)(std::uint64_t seed);
};

Scene earthquakeScene(std::uint64_t) {
  return loadSceneYaml(builtinSceneDirectory() + "/earthquake.yaml");
}
Scene caveScene(std::uint64_t) { return makeCaveScene(); }

/// The registry, in the order of builtinSceneNames().
constexpr std::array<Generator, 6> kGenerators{{
    {"earthquake", false, false, earthquakeScene},
    {"cave", false, true, caveScene},
    {"earthquake-gen", true, true, makeEarthquakeGen},
    {"cave-gen", true, true, makeCaveGen},
    {"office-gen", true, true, makeOfficeGen},
    {"cave-gen-large", true, true, makeCaveGenLarge},
}};

bool splitSeed(const std::string& name, std::string& base, std::uint64_t& seed) {
  base = name;
  seed = 0;
  const auto colon = name.find(':');
  if (colon == std::string::npos) return true;
  base = name.substr(0, colon);
  const std::string digits = name.substr(colon + 1);
  if (digits.empty() || digits.size() > 18 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return false;
  }
  seed = std::stoull(digits);
  return true;
}

/// The generator `name` ("<name>" or, for a family, "<name>:SEED") names; nullptr when none.
const Generator* findGenerator(const std::string& name, std::uint64_t& seed) {
  std::string base;
  if (!splitSeed(name, base, seed)) return nullptr;
  for (const Generator& g : kGenerators) {
    if (base == g.name && (g.seeded || name == base)) return &g;
  }
  return nullptr;
}

}  // namespace

std::vector<ClueRule> defaultClueRules() {
  return {{"blood", 2, 0.4, 1.5},  {"dog", 1, 1.0, 3.0},    {"radio", 1, 1.0, 3.0},
          {"helmet", 1, 0.5, 2.5}, {"rubble", 3, 2.0, 5.0}, {"plant", 1, 0, 0},
          {"ball", 1, 0, 0},       {"toy", 1, 0, 0},        {"chair", 1, 0, 0}};
}

std::vector<std::string> builtinSceneNames() {
  std::vector<std::string> names;
  for (const Generator& g : kGenerators) names.emplace_back(g.name);
  return names;
}

bool isBuiltinScene(const std::string& name) {
  std::uint64_t seed = 0;
  return findGenerator(name, seed) != nullptr;
}

std::string builtinSceneDirectory() { return dataDirectory() + "/scenes"; }

Scene builtinScene(const std::string& name) {
  std::string base;
  std::uint64_t seed = 0;
  if (!splitSeed(name, base, seed))
    fail("scene '", name, "': the seed after ':' must be a non-negative integer");
  if (const Generator* g = findGenerator(name, seed)) return g->build(seed);
  std::string names;
  for (const auto& n : builtinSceneNames()) names += (names.empty() ? "" : ", ") + n;
  fail("unknown built-in scene '", name, "' (accepted: ", names, "; the -gen families take :SEED)");
}

Scene generateScene(const std::string& type, std::uint64_t seed) {
  std::string accepted;
  for (const Generator& g : kGenerators) {
    if (!g.in_yaml) continue;
    if (type == g.name) return g.build(seed);
    accepted += (accepted.empty() ? "" : ", ") + std::string(g.name);
  }
  fail("unknown generator type '", type, "' (accepted: ", accepted, ")");
}

}  // namespace stem::sim
