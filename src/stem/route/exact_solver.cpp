#include <cstdint>
#include <limits>

#include "stem/core/error.h"
#include "stem/route/solver_common.h"
#include "stem/route/solvers.h"

namespace stem::route {

ExactSolver::ExactSolver(const ExactConfig& config) : config_(config) { config_.validate(); }

RouteResult ExactSolver::solve(const RouteProblem& problem, const StopCondition& stop,
                               std::uint64_t seed) const {
  RouteResult result;
  detail::Budget budget(stop);
  if (detail::startSolve(problem, stop, type(), seed, result)) {
    result.time_ms = budget.elapsedMs();
    return result;
  }
  const int customers = problem.numNodes() - 1;
  if (customers > config_.max_customers) {
    fail("ExactSolver: ", customers,
         " customers: must be <= ExactConfig.max_customers = ", config_.max_customers,
         " (dynamic programming over subsets)");
  }
  const bool closed =
      problem.objective == Objective::kMlpClosed || problem.objective == Objective::kTspClosed;
  const double beta = problem.pathLengthWeight();
  const double end_weight = problem.objective == Objective::kMlpClosed ? 1.0 : 0.0;
  const int N = customers;
  const std::size_t subsets = std::size_t{1} << N;
  auto node = [](int k) { return k + 1; };

  std::vector<double> mass(subsets, 0.0);
  for (std::size_t s = 1; s < subsets; ++s) {
    int low = 0;
    while (!((s >> low) & 1U)) ++low;
    mass[s] = mass[s & (s - 1)] + problem.weightOf(node(low));
  }
  const double total = mass[subsets - 1] + end_weight;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const auto width = static_cast<std::size_t>(N);
  std::vector<double> dp(subsets * width, kInf);
  std::vector<std::int8_t> parent(subsets * width, -1);
  for (int k = 0; k < N; ++k) {
    dp[(std::size_t{1} << k) * width + static_cast<std::size_t>(k)] =
        problem.costs(0, node(k)) * (beta + total);
  }
  for (std::size_t s = 1; s < subsets; ++s) {
    const double factor = beta + total - mass[s];
    for (int k = 0; k < N; ++k) {
      const double value = dp[s * width + static_cast<std::size_t>(k)];
      if (value == kInf) continue;
      for (int j = 0; j < N; ++j) {
        if ((s >> j) & 1U) continue;
        const std::size_t t = s | (std::size_t{1} << j);
        const double candidate = value + problem.costs(node(k), node(j)) * factor;
        double& slot = dp[t * width + static_cast<std::size_t>(j)];
        if (candidate < slot) {
          slot = candidate;
          parent[t * width + static_cast<std::size_t>(j)] = static_cast<std::int8_t>(k);
        }
      }
    }
  }
  const std::size_t full = subsets - 1;
  double best = kInf;
  int last = 0;
  for (int k = 0; k < N; ++k) {
    double value = dp[full * width + static_cast<std::size_t>(k)];
    if (closed) value += problem.costs(node(k), 0) * (beta + end_weight);
    if (value < best) {
      best = value;
      last = k;
    }
  }
  std::vector<int> reversed_order;
  std::size_t s = full;
  int k = last;
  while (k >= 0) {
    reversed_order.push_back(node(k));
    const int previous = parent[s * width + static_cast<std::size_t>(k)];
    s &= ~(std::size_t{1} << k);
    k = previous;
  }
  result.order.assign(1, 0);
  result.order.insert(result.order.end(), reversed_order.rbegin(), reversed_order.rend());
  result.objective = evaluateTour(problem, result.order);
  result.status = SolveStatus::kOptimal;
  result.history.push_back(Improvement{0, budget.elapsedMs(), result.objective});
  result.time_ms = budget.elapsedMs();
  return result;
}

}  // namespace stem::route
