#pragma once
// The routing problems of the target search planner and of its baselines.
//
// Nodes 0..n-1 with node 0 the start (the robot). A tour is an order `order` of all n nodes with
// order[0] == 0. Arrival times: a(order[0]) = 0, a(order[k]) = a(order[k-1]) + c(order[k-1],
// order[k]).
//  * kWmlp       open path, minimise sum_{i >= 1} w_i a_i + w_end a_last  (the paper's weighted
//                minimum latency; w_end = RouteProblem::end_weight, 0 in the paper, is the weight
//                of whatever is reached only after the path's end).
//  * kMlp        open path, unit weights (classical minimum latency / traveling repairman).
//  * kMlpClosed  unit weights plus the arrival back at node 0 (the literature's MLP convention,
//                n latencies in total: n - 1 customers and the return).
//  * kTspOpen    open path from node 0 with a free end, minimise its length a(order[n-1]).
//  * kTspClosed  closed tour, length including the return arc to node 0.

#include <span>
#include <string_view>
#include <vector>

#include "stem/route/cost_matrix.h"

namespace stem::route {

enum class Objective { kWmlp, kMlp, kMlpClosed, kTspOpen, kTspClosed };

/// "wmlp", "mlp", "mlp-closed", "tsp-open", "tsp".
std::string_view toString(Objective objective);
/// Inverse of toString; throws stem::Error listing the accepted names.
Objective parseObjective(std::string_view name);

struct RouteProblem {
  /// n x n travel costs (row = from), finite and >= 0; node 0 = start.
  CostMatrix costs;
  /// Node weights w_i >= 0 (finite), size n; w_0 is ignored. Used by kWmlp only; may be empty for
  /// the other objectives.
  std::vector<double> weights;
  Objective objective = Objective::kWmlp;
  /// kWmlp only: weight w_end >= 0 (finite) of the arrival at the path's last node, the mass that
  /// can be collected only after the whole path (the planner's expected-time objective: the
  /// target belief beyond the current frontier viewpoints). 0 gives the paper's WMLP.
  double end_weight = 0.0;
  /// Optional warm start, a hint that does not change the objective: distinct nodes in [0, n)
  /// (node 0, if listed, first), e.g. the previous planning iteration's tour mapped to the current
  /// nodes by warmStartOrder(). The LNS starts from this order with the unlisted nodes added by
  /// cheapest insertion, then local search; empty = cold start (cheapest insertion of all nodes).
  /// The other solvers ignore it.
  std::vector<int> initial_order = {};

  int numNodes() const { return costs.size(); }
  /// Throws stem::Error naming RouteProblem.<field> for: n == 0, bad costs, weights of the wrong
  /// size (kWmlp) or negative / non-finite weights or end_weight, an initial_order entry out of
  /// [0, n), repeated, or 0 anywhere but first.
  void validate() const;
  /// Weight of the open path's length (arrival at the last node) in the objective: 1 for TSP,
  /// end_weight for kWmlp, 0 for MLP (a closed objective's return arc is handled separately).
  double pathLengthWeight() const;
  /// Weight of node i under the objective (0 for TSP, 1 for MLP, w_i for WMLP; 0 for node 0).
  double weightOf(int node) const;
};

/// Throws stem::Error unless `order` is a permutation of 0..n-1 starting with 0.
void checkTour(const RouteProblem& problem, std::span<const int> order);
/// Objective value of `order` (checked with checkTour), computed the obvious way.
double evaluateTour(const RouteProblem& problem, std::span<const int> order);
/// Carries a previous tour over to the current nodes (for RouteProblem::initial_order):
/// `previous_order` lists previous node ids (any order; node 0 = the start); `current_of` maps a
/// previous id to its current id, or -1 when that node is gone (ids mapped to 0 are skipped too).
/// Nodes still present keep their relative order; the start comes first. Throws stem::Error for a
/// previous id outside current_of or two previous ids mapped to the same current node.
std::vector<int> warmStartOrder(std::span<const int> previous_order,
                                std::span<const int> current_of);

/// Arrival time at every node (indexed by node, not by position), a(0) = 0.
std::vector<double> arrivalTimes(const CostMatrix& costs, std::span<const int> order);

}  // namespace stem::route
