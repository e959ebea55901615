#pragma once
// Internal helpers shared by the solver implementations.

#include <cstdint>

#include "stem/core/timer.h"
#include "stem/route/route_state.h"
#include "stem/route/solver.h"

namespace stem::route::detail {

/// Tracks the stop condition of an anytime loop.
class Budget {
 public:
  explicit Budget(const StopCondition& stop) : stop_(stop) {}
  /// True (and sets status()) when the next round must not start.
  bool exhausted(int rounds, int rounds_without_improvement);
  SolveStatus status() const { return status_; }
  double elapsedMs() const { return watch_.elapsedMs(); }

 private:
  StopCondition stop_;
  Stopwatch watch_;
  SolveStatus status_ = SolveStatus::kRoundLimit;
};

/// Validates the inputs and, for n <= 3 nodes, fills `result` with the exact optimum of `problem`
/// (returns true). Starts the result's bookkeeping (solver, seed) in any case.
bool startSolve(const RouteProblem& problem, const StopCondition& stop, SolverType solver,
                std::uint64_t seed, RouteResult& result);

/// The original-node order of an engine route (drops the end copy).
std::vector<int> orderOf(const SearchInstance& instance, const std::vector<int>& route);

}  // namespace stem::route::detail
