#include "stem/core/error.h"
#include "stem/route/solver_common.h"
#include "stem/route/solvers.h"

namespace stem::route {

GreedySolver::GreedySolver(SolverType type) : type_(type) {
  if (type != SolverType::kGreedyWeight && type != SolverType::kGreedyNearest) {
    fail("GreedySolver: type = ", toString(type), ": must be greedy or greedy-nearest");
  }
}

RouteResult GreedySolver::solve(const RouteProblem& problem, const StopCondition& stop,
                                std::uint64_t seed) const {
  RouteResult result;
  detail::Budget budget(stop);
  if (detail::startSolve(problem, stop, type(), seed, result)) {
    result.time_ms = budget.elapsedMs();
    return result;
  }
  const int n = problem.numNodes();
  std::vector<char> visited(static_cast<std::size_t>(n), 0);
  std::vector<int> order{0};
  visited[0] = 1;
  int at = 0;
  const bool by_weight = type_ == SolverType::kGreedyWeight;
  for (int step = 1; step < n; ++step) {
    int next = -1;
    for (int v = 1; v < n; ++v) {
      if (visited[static_cast<std::size_t>(v)]) continue;
      if (next < 0) {
        next = v;
        continue;
      }
      const double wv = problem.weightOf(v), wn = problem.weightOf(next);
      const double cv = problem.costs(at, v), cn = problem.costs(at, next);
      const bool better =
          by_weight ? (wv > wn || (wv == wn && cv < cn)) : (cv < cn || (cv == cn && wv > wn));
      if (better) next = v;  // full ties keep the lower index
    }
    visited[static_cast<std::size_t>(next)] = 1;
    order.push_back(next);
    at = next;
  }
  result.order = std::move(order);
  result.objective = evaluateTour(problem, result.order);
  result.status = SolveStatus::kCompleted;
  result.history.push_back(Improvement{0, budget.elapsedMs(), result.objective});
  result.time_ms = budget.elapsedMs();
  return result;
}

}  // namespace stem::route
