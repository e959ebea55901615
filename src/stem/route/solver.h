#pragma once
// Route solvers behind one interface and a factory keyed by a named enum (STYLE.md rules 4, 9, 10).
//
//   RouteProblem problem{costs, weights, Objective::kWmlp};
//   auto solver = makeRouteSolver(SolverType::kLns);
//   RouteResult result = solver->solve(problem, StopCondition{}, /*seed=*/7);
//   // result.order[0] == 0, result.objective == evaluateTour(problem, result.order)
//
// Determinism: with the same problem, config, seed and a stop condition without a time limit, a
// solver returns bit-identical results on every run. A time limit makes the result depend on the
// machine's speed (the anytime use of the benchmarks and of `stem tour`).

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "stem/route/problem.h"

namespace stem::route {

enum class SolverType { kLns, kTsp, kGreedyWeight, kGreedyNearest, kExact };
/// "lns", "tsp", "greedy" (highest weight first), "greedy-nearest", "exact".
std::string_view toString(SolverType type);
/// Inverse of toString; throws stem::Error listing the accepted names.
SolverType parseSolverType(std::string_view name);

/// When an anytime solver stops: the first limit reached. Constructive solvers ignore it.
struct StopCondition {
  /// Improvement rounds (LNS destroy/repair rounds, TSP perturbation rounds); the paper used 100.
  int max_rounds = 100;
  /// Wall-clock budget in milliseconds; 0 = no time limit.
  double time_limit_ms = 0.0;
  /// Stop after this many consecutive rounds without improving the best tour; 0 = never.
  int max_rounds_without_improvement = 0;

  /// Throws stem::Error naming StopCondition.<field>.
  void validate() const;
};

enum class SolveStatus {
  kOptimal,        ///< proven optimal (exact solver, or n <= 3)
  kCompleted,      ///< constructive heuristic finished
  kRoundLimit,     ///< max_rounds reached
  kTimeLimit,      ///< time_limit_ms reached
  kNoImprovement,  ///< max_rounds_without_improvement reached
};
std::string_view toString(SolveStatus status);

/// One improvement of the best objective (for anytime profiles).
struct Improvement {
  int round = 0;
  double time_ms = 0.0;
  double objective = 0.0;
};

struct RouteResult {
  /// Visiting order of all nodes, order[0] == 0 (the return to 0 of closed objectives is implicit).
  std::vector<int> order;
  /// evaluateTour(problem, order).
  double objective = 0.0;
  SolveStatus status = SolveStatus::kCompleted;
  SolverType solver = SolverType::kLns;
  /// Rounds performed (0 for constructive and exact solvers).
  int rounds = 0;
  /// Wall-clock time of solve() in milliseconds.
  double time_ms = 0.0;
  std::uint64_t seed = 0;
  /// Every improvement of the best tour, in order (the first entry is the initial tour), with the
  /// problem's objective of that tour (TspSolver improves path length, so for latency objectives
  /// its history need not decrease).
  std::vector<Improvement> history;
};

/// Parameters of the large neighbourhood search (paper: destroy up to 30%, cheapest insertion,
/// 2-opt, only-improving acceptance, 100 rounds).
struct LnsConfig {
  /// Each round removes between 1 and ceil(max_destroy_fraction * customers) random customers.
  double max_destroy_fraction = 0.3;
  /// Upper bound on the removed customers per round whatever the fraction; 0 = no bound.
  int max_destroy_count = 0;
  /// Half of the rounds repair with noisy cheapest insertion: each insertion cost is scaled by a
  /// random factor in [1 - insertion_noise, 1 + insertion_noise]; 0 = always exact cheapest.
  double insertion_noise = 0.2;
  /// Fraction of rounds that remove a random contiguous string of the route instead of a random
  /// subset (same size distribution).
  double string_removal_fraction = 0.3;
  /// Local search after each repair: 2-opt always; or-opt (blocks of 1..3, both directions) and
  /// swap when enabled (the paper used 2-opt only).
  bool use_or_opt = true;
  bool use_swap = true;
  /// Or-opt only tries insertion next to one of this many nearest neighbours of the block's ends
  /// (long moves are the destroy / repair's job); 0 = every position. 2-opt and swap stay full.
  int neighbours = 12;
  /// Record-to-record acceptance: a repaired tour becomes the current one when its objective is
  /// below best * (1 + acceptance_threshold); 0 = only improving tours (the paper).
  double acceptance_threshold = 0.01;
  /// Return to the best tour after this many rounds without improving it; 0 = never.
  int restart_after_rounds = 50;

  void validate() const;
};

/// Parameters of the TSP solver: iterated local search (2-opt + or-opt + swap on neighbour
/// lists, double-bridge perturbation), an LKH-class substitute for the paper's LKH baseline.
struct TspConfig {
  /// Candidate neighbours per node for 2-opt and or-opt moves (0 = all nodes).
  int neighbours = 10;
  /// Longest segment moved by a double-bridge perturbation (bounded by a third of the route too).
  int max_perturbation_segment = 50;
  /// Return to the best tour after this many rounds without improving it; 0 = never.
  int restart_after_rounds = 50;

  void validate() const;
};

struct ExactConfig {
  /// Largest number of customers (nodes besides the start) accepted; memory is
  /// 2^N * N * 9 bytes, so 20 uses about 190 MB.
  int max_customers = 16;

  void validate() const;
};

struct RouteSolverConfig {
  LnsConfig lns;
  TspConfig tsp;
  ExactConfig exact;

  void validate() const;
};

class RouteSolver {
 public:
  virtual ~RouteSolver() = default;
  virtual SolverType type() const = 0;
  /// Solves `problem` (validated; throws stem::Error on bad input). Problems with n <= 3 nodes
  /// are solved exactly by every solver (status kOptimal).
  virtual RouteResult solve(const RouteProblem& problem, const StopCondition& stop,
                            std::uint64_t seed) const = 0;
};

/// Validates `config` and returns the solver; throws stem::Error on a bad config.
std::unique_ptr<RouteSolver> makeRouteSolver(SolverType type, const RouteSolverConfig& config = {});

}  // namespace stem::route
