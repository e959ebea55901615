#pragma once
// Internal building blocks of the route solvers, on top of RouteState (all moves O(1) to evaluate).

#include <vector>

#include "stem/core/random.h"
#include "stem/route/route_state.h"

namespace stem::route {

struct LocalSearchOptions {
  bool or_opt = true;  ///< blocks of 1..3 nodes, both orientations
  bool swap = true;    ///< exchange two nodes
  /// Candidate lists (SearchInstance::nearestNeighbours); nullptr = full neighbourhoods.
  /// Restricts or-opt (and 2-opt unless full_two_opt) to moves that create an arc to a candidate
  /// neighbour.
  const std::vector<std::vector<int>>* neighbours = nullptr;
  bool full_two_opt = false;
};

/// True when `candidate` is better than `reference` by more than rounding noise.
bool improves(double candidate, double reference);

/// Randomised variable neighbourhood descent (best improvement per neighbourhood, neighbourhoods
/// drawn at random, the list reset after each improvement) to a local optimum.
/// Returns the final objective.
double localSearch(RouteState& state, Random& rng, const LocalSearchOptions& options);

/// Inserts `nodes` (not in the route) one at a time, each time the (node, position) pair of
/// least objective increase (ties: first found). O(|nodes|^2 * route size).
/// With `rng` and noise > 0, each candidate's objective increase is multiplied by a uniform
/// factor in [1 - noise, 1 + noise] (randomised repair, so that a destroyed local optimum is not
/// simply rebuilt).
void cheapestInsertion(RouteState& state, std::vector<int> nodes, Random* rng = nullptr,
                       double noise = 0.0);

/// Double-bridge perturbation: exchanges two adjacent random segments (each at most
/// min(max_segment, max(1, movable / 3)) long) of the movable part; a swap when fewer than 3
/// movable nodes.
void doubleBridge(RouteState& state, Random& rng, int max_segment);

}  // namespace stem::route
