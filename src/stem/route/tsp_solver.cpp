#include <numeric>

#include "stem/core/random.h"
#include "stem/route/local_search.h"
#include "stem/route/solver_common.h"
#include "stem/route/solvers.h"

namespace stem::route {

TspSolver::TspSolver(const TspConfig& config) : config_(config) { config_.validate(); }

RouteResult TspSolver::solve(const RouteProblem& problem, const StopCondition& stop,
                             std::uint64_t seed) const {
  problem.validate();
  RouteProblem tsp{problem.costs, {}, Objective::kTspOpen};
  if (problem.objective == Objective::kMlpClosed || problem.objective == Objective::kTspClosed) {
    tsp.objective = Objective::kTspClosed;
  }
  RouteResult result;
  detail::Budget budget(stop);
  if (detail::startSolve(tsp, stop, type(), seed, result)) {
    result.objective = evaluateTour(problem, result.order);
    result.history.front().objective = result.objective;
    result.time_ms = budget.elapsedMs();
    return result;
  }
  const SearchInstance instance(tsp);
  Random rng(seed);
  const auto neighbours =
      instance.nearestNeighbours(config_.neighbours > 0 ? config_.neighbours : instance.numNodes());
  LocalSearchOptions options;
  options.or_opt = true;
  options.swap = false;
  options.neighbours = &neighbours;

  std::vector<int> all(static_cast<std::size_t>(problem.numNodes() - 1));
  std::iota(all.begin(), all.end(), 1);
  RouteState current(instance);
  cheapestInsertion(current, all);
  localSearch(current, rng, options);
  RouteState best = current;
  double best_length = best.objective();
  double current_length = best_length;
  result.history.push_back(Improvement{
      0, budget.elapsedMs(), evaluateTour(problem, detail::orderOf(instance, best.route()))});

  int rounds = 0;
  int without_improvement = 0;
  RouteState trial(instance);
  while (!budget.exhausted(rounds, without_improvement)) {
    ++rounds;
    trial = current;
    doubleBridge(trial, rng, config_.max_perturbation_segment);
    const double length = localSearch(trial, rng, options);
    if (improves(length, best_length)) {
      best = trial;
      best_length = length;
      without_improvement = 0;
      result.history.push_back(
          Improvement{rounds, budget.elapsedMs(),
                      evaluateTour(problem, detail::orderOf(instance, best.route()))});
    } else {
      ++without_improvement;
    }
    if (!improves(current_length, length)) {  // accept equal or better
      current = trial;
      current_length = length;
    }
    if (config_.restart_after_rounds > 0 && without_improvement > 0 &&
        without_improvement % config_.restart_after_rounds == 0) {
      current = best;
      current_length = best_length;
    }
  }
  result.order = detail::orderOf(instance, best.route());
  result.objective = evaluateTour(problem, result.order);
  result.status = budget.status();
  result.rounds = rounds;
  result.time_ms = budget.elapsedMs();
  return result;
}

}  // namespace stem::route
