#include "stem/route/solver.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "stem/core/error.h"
#include "stem/route/solver_common.h"
#include "stem/route/solvers.h"

namespace stem::route {

std::string_view toString(SolverType type) {
  switch (type) {
    case SolverType::kLns:
      return "lns";
    case SolverType::kTsp:
      return "tsp";
    case SolverType::kGreedyWeight:
      return "greedy";
    case SolverType::kGreedyNearest:
      return "greedy-nearest";
    case SolverType::kExact:
      return "exact";
  }
  return "unknown";
}

SolverType parseSolverType(std::string_view name) {
  for (SolverType t : {SolverType::kLns, SolverType::kTsp, SolverType::kGreedyWeight,
                       SolverType::kGreedyNearest, SolverType::kExact}) {
    if (name == toString(t)) return t;
  }
  fail("solver = '", name, "': must be one of lns, tsp, greedy, greedy-nearest, exact");
}

std::string_view toString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kOptimal:
      return "optimal";
    case SolveStatus::kCompleted:
      return "completed";
    case SolveStatus::kRoundLimit:
      return "round_limit";
    case SolveStatus::kTimeLimit:
      return "time_limit";
    case SolveStatus::kNoImprovement:
      return "no_improvement";
  }
  return "unknown";
}

void StopCondition::validate() const {
  checkField(max_rounds >= 0, "StopCondition", "max_rounds", max_rounds, "must be >= 0");
  checkField(std::isfinite(time_limit_ms) && time_limit_ms >= 0.0, "StopCondition", "time_limit_ms",
             time_limit_ms, "must be finite and >= 0 (0 = no limit)");
  checkField(max_rounds_without_improvement >= 0, "StopCondition", "max_rounds_without_improvement",
             max_rounds_without_improvement, "must be >= 0 (0 = no limit)");
}

void LnsConfig::validate() const {
  checkField(max_destroy_fraction > 0.0 && max_destroy_fraction <= 1.0, "LnsConfig",
             "max_destroy_fraction", max_destroy_fraction, "must be in (0, 1]");
  checkField(neighbours >= 0, "LnsConfig", "neighbours", neighbours, "must be >= 0 (0 = all)");
  checkField(max_destroy_count >= 0, "LnsConfig", "max_destroy_count", max_destroy_count,
             "must be >= 0 (0 = no bound)");
  checkField(insertion_noise >= 0.0 && insertion_noise < 1.0, "LnsConfig", "insertion_noise",
             insertion_noise, "must be in [0, 1)");
  checkField(string_removal_fraction >= 0.0 && string_removal_fraction <= 1.0, "LnsConfig",
             "string_removal_fraction", string_removal_fraction, "must be in [0, 1]");
  checkField(std::isfinite(acceptance_threshold) && acceptance_threshold >= 0.0, "LnsConfig",
             "acceptance_threshold", acceptance_threshold, "must be finite and >= 0");
  checkField(restart_after_rounds >= 0, "LnsConfig", "restart_after_rounds", restart_after_rounds,
             "must be >= 0 (0 = never)");
}

void TspConfig::validate() const {
  checkField(neighbours >= 0, "TspConfig", "neighbours", neighbours, "must be >= 0 (0 = all)");
  checkField(max_perturbation_segment >= 1, "TspConfig", "max_perturbation_segment",
             max_perturbation_segment, "must be >= 1");
  checkField(restart_after_rounds >= 0, "TspConfig", "restart_after_rounds", restart_after_rounds,
             "must be >= 0 (0 = never)");
}

void ExactConfig::validate() const {
  checkField(max_customers >= 0 && max_customers <= 20, "ExactConfig", "max_customers",
             max_customers, "must be in [0, 20]");
}

void RouteSolverConfig::validate() const {
  lns.validate();
  tsp.validate();
  exact.validate();
}

std::unique_ptr<RouteSolver> makeRouteSolver(SolverType type, const RouteSolverConfig& config) {
  config.validate();
  switch (type) {
    case SolverType::kLns:
      return std::make_unique<WmlpLnsSolver>(config.lns);
    case SolverType::kTsp:
      return std::make_unique<TspSolver>(config.tsp);
    case SolverType::kGreedyWeight:
    case SolverType::kGreedyNearest:
      return std::make_unique<GreedySolver>(type);
    case SolverType::kExact:
      return std::make_unique<ExactSolver>(config.exact);
  }
  fail("makeRouteSolver: unknown solver type ", static_cast<int>(type));
}

namespace detail {

bool Budget::exhausted(int rounds, int rounds_without_improvement) {
  if (rounds >= stop_.max_rounds) {
    status_ = SolveStatus::kRoundLimit;
    return true;
  }
  if (stop_.max_rounds_without_improvement > 0 &&
      rounds_without_improvement >= stop_.max_rounds_without_improvement) {
    status_ = SolveStatus::kNoImprovement;
    return true;
  }
  if (stop_.time_limit_ms > 0.0 && watch_.elapsedMs() >= stop_.time_limit_ms) {
    status_ = SolveStatus::kTimeLimit;
    return true;
  }
  return false;
}

bool startSolve(const RouteProblem& problem, const StopCondition& stop, SolverType solver,
                std::uint64_t seed, RouteResult& result) {
  problem.validate();
  stop.validate();
  result = RouteResult{};
  result.solver = solver;
  result.seed = seed;
  const int n = problem.numNodes();
  if (n > 3) return false;
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::vector<int> best = order;
  double best_objective = evaluateTour(problem, order);
  while (std::next_permutation(order.begin() + 1, order.end())) {
    const double objective = evaluateTour(problem, order);
    if (objective < best_objective) {
      best_objective = objective;
      best = order;
    }
  }
  result.order = best;
  result.objective = best_objective;
  result.status = SolveStatus::kOptimal;
  result.history.push_back(Improvement{0, 0.0, best_objective});
  return true;
}

std::vector<int> orderOf(const SearchInstance& instance, const std::vector<int>& route) {
  std::vector<int> order;
  order.reserve(route.size());
  for (int v : route) {
    if (v < instance.numProblemNodes()) order.push_back(v);
  }
  return order;
}

}  // namespace detail
}  // namespace stem::route
