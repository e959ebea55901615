#pragma once
// Built-in scenes and procedural scene generators (docs/scenes.md describes every rule).
//  * "earthquake": the paper's Earthquake world, scenes/earthquake.yaml (published layout);
//  * "cave": the paper's cave section, tile layout at 7.5 m pitch with procedural closed tunnels;
//  * "earthquake-gen[:SEED]", "cave-gen[:SEED]": procedural families (rooms, walls with gaps,
//    rubble, clutter / branching tunnels with height changes), target hidden from the start, clues
//    placed by the fixed ClueRules below. SEED defaults to 0.
//  * "office-gen[:SEED]": a 30 x 30 x 2.5 m office floor for exploration at scale (issue 15);
//  * "cave-gen-large[:SEED]": cave-gen on a lattice of 8x the nodes (issue 15).

#include <cstdint>
#include <string>
#include <vector>

#include "stem/sim/scene.h"

namespace stem::sim {

/// Placement rules for semantic clues of the procedural families. Distances are horizontal
/// distances [m] between the clue's centre and the target's centre. The rules depend only on each
/// label's relationship to the target and are not tuned to favour any method.
struct ClueRule {
  std::string label;
  int count = 1;
  double min_distance_m = 0.0;
  double max_distance_m = 0.0;  ///< <= 0: anywhere in the exploration box (distractor)
};
/// The rules used by earthquake-gen and cave-gen (human target):
/// blood 2 within [0.4, 1.5] m; dog 1 and radio 1 within [1, 3] m; helmet 1 within [0.5, 2.5] m;
/// rubble 3 within [2, 5] m; distractors plant, ball, toy, chair 1 each anywhere.
std::vector<ClueRule> defaultClueRules();

/// Names accepted by builtinScene() without the optional ":SEED" suffix.
std::vector<std::string> builtinSceneNames();
/// True for "earthquake", "cave", "earthquake-gen", "cave-gen", "office-gen", "cave-gen-large"
/// and the families with ":SEED".
bool isBuiltinScene(const std::string& name);
/// Builds a built-in scene; throws stem::Error for unknown names or bad seeds.
Scene builtinScene(const std::string& name);
/// Generators usable from YAML (`generator: {type, seed}`): "cave", "earthquake-gen", "cave-gen",
/// "office-gen", "cave-gen-large".
Scene generateScene(const std::string& type, std::uint64_t seed);

/// The paper's cave section (stem_original.md 7.2).
Scene makeCaveScene();
Scene makeEarthquakeGen(std::uint64_t seed);
Scene makeCaveGen(std::uint64_t seed);
/// office-gen: a 30 x 30 x 2.5 m office floor (corridors, rooms with doors, desks); docs/scenes.md.
Scene makeOfficeGen(std::uint64_t seed);
/// cave-gen-large: the cave-gen rules on a 12 x 8 lattice (96 nodes, 8x cave-gen's 12), about
/// 90 x 64 m; docs/scenes.md.
Scene makeCaveGenLarge(std::uint64_t seed);
/// Directory of the built-in scene files: dataDirectory()/scenes (stem/core/paths.h).
std::string builtinSceneDirectory();

}  // namespace stem::sim
