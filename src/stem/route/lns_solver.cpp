#include <algorithm>
#include <cmath>
#include <numeric>

#include "stem/core/random.h"
#include "stem/route/local_search.h"
#include "stem/route/solver_common.h"
#include "stem/route/solvers.h"

namespace stem::route {

WmlpLnsSolver::WmlpLnsSolver(const LnsConfig& config) : config_(config) { config_.validate(); }

RouteResult WmlpLnsSolver::solve(const RouteProblem& problem, const StopCondition& stop,
                                 std::uint64_t seed) const {
  RouteResult result;
  detail::Budget budget(stop);
  if (detail::startSolve(problem, stop, type(), seed, result)) {
    result.time_ms = budget.elapsedMs();
    return result;
  }
  const SearchInstance instance(problem);
  Random rng(seed);
  LocalSearchOptions options;
  options.or_opt = config_.use_or_opt;
  options.swap = config_.use_swap;
  std::vector<std::vector<int>> neighbours;
  if (config_.neighbours > 0) {
    neighbours = instance.nearestNeighbours(config_.neighbours);
    options.neighbours = &neighbours;
    options.full_two_opt = true;
  }

  const int customers = problem.numNodes() - 1;
  std::vector<int> all(static_cast<std::size_t>(customers));
  std::iota(all.begin(), all.end(), 1);

  RouteState current(instance);
  if (problem.initial_order.empty()) {
    cheapestInsertion(current, all);
  } else {
    // Warm start: the listed nodes in their order, the others by cheapest insertion.
    std::vector<int> route{0};
    std::vector<char> listed(static_cast<std::size_t>(problem.numNodes()), 0);
    for (int v : problem.initial_order) {
      if (v != 0) route.push_back(v);
      listed[static_cast<std::size_t>(v)] = 1;
    }
    if (instance.closed()) route.push_back(problem.numNodes());
    current.assign(std::move(route));
    std::vector<int> missing;
    for (int v : all) {
      if (listed[static_cast<std::size_t>(v)] == 0) missing.push_back(v);
    }
    cheapestInsertion(current, missing);
  }
  localSearch(current, rng, options);
  RouteState best = current;
  double best_objective = best.objective();
  double current_objective = best_objective;
  result.history.push_back(Improvement{0, budget.elapsedMs(), best_objective});

  int max_destroy = std::max(1, static_cast<int>(std::ceil(config_.max_destroy_fraction *
                                                           static_cast<double>(customers))));
  if (config_.max_destroy_count > 0) max_destroy = std::min(max_destroy, config_.max_destroy_count);
  max_destroy = std::min(max_destroy, customers);
  int rounds = 0;
  int without_improvement = 0;
  std::vector<int> positions(static_cast<std::size_t>(customers));
  RouteState trial(instance);
  while (!budget.exhausted(rounds, without_improvement)) {
    ++rounds;
    trial = current;
    // Destroy: k random customers, either a random subset (the paper) or a contiguous string.
    const int k = static_cast<int>(rng.uniformInt(1, max_destroy));
    std::vector<int> removed_positions;
    std::vector<int> removed_nodes;
    if (rng.bernoulli(config_.string_removal_fraction)) {
      const int first = static_cast<int>(rng.uniformInt(1, customers - k + 1));
      for (int p = first; p < first + k; ++p) removed_positions.push_back(p);
    } else {
      std::iota(positions.begin(), positions.end(), 1);  // partial Fisher-Yates
      for (int r = 0; r < k; ++r) {
        const auto pick = static_cast<std::size_t>(rng.uniformInt(r, customers - 1));
        std::swap(positions[static_cast<std::size_t>(r)], positions[pick]);
        removed_positions.push_back(positions[static_cast<std::size_t>(r)]);
      }
    }
    for (int p : removed_positions)
      removed_nodes.push_back(trial.route()[static_cast<std::size_t>(p)]);
    trial.removePositions(removed_positions);
    // Repair (exact or noisy cheapest insertion) and improve.
    const bool noisy = rng.bernoulli(0.5);
    cheapestInsertion(trial, removed_nodes, &rng, noisy ? config_.insertion_noise : 0.0);
    const double objective = localSearch(trial, rng, options);

    if (improves(objective, best_objective)) {
      best = trial;
      best_objective = objective;
      current = trial;
      current_objective = objective;
      without_improvement = 0;
      result.history.push_back(Improvement{rounds, budget.elapsedMs(), best_objective});
      continue;
    }
    ++without_improvement;
    if (improves(objective, current_objective) ||
        objective < best_objective + config_.acceptance_threshold * std::abs(best_objective)) {
      current = trial;
      current_objective = objective;
    }
    if (config_.restart_after_rounds > 0 &&
        without_improvement % config_.restart_after_rounds == 0) {
      current = best;
      current_objective = best_objective;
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
