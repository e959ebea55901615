#pragma once
// The concrete route solvers (normally created through makeRouteSolver in solver.h).

#include "stem/route/solver.h"

namespace stem::route {

/// The paper's target search planner: large neighbourhood search for the problem's own objective.
/// Initial tour by cheapest insertion + local search; each round destroys 1..30% of the customers
/// at random, repairs by cheapest insertion and descends with 2-opt (+ or-opt, swap); keeps the
/// best.
class WmlpLnsSolver final : public RouteSolver {
 public:
  explicit WmlpLnsSolver(const LnsConfig& config = {});
  SolverType type() const override { return SolverType::kLns; }
  RouteResult solve(const RouteProblem& problem, const StopCondition& stop,
                    std::uint64_t seed) const override;

 private:
  LnsConfig config_;
};

/// The TSP baseline: always minimises the path length, open from node 0 (objectives kWmlp, kMlp,
/// kTspOpen) or closed (kMlpClosed, kTspClosed); result.objective is then evaluated under the
/// problem's own objective. Iterated local search with neighbour lists and double bridges.
class TspSolver final : public RouteSolver {
 public:
  explicit TspSolver(const TspConfig& config = {});
  SolverType type() const override { return SolverType::kTsp; }
  RouteResult solve(const RouteProblem& problem, const StopCondition& stop,
                    std::uint64_t seed) const override;

 private:
  TspConfig config_;
};

/// Greedy baselines. kGreedyWeight: next = unvisited node of highest weight (the paper's "highest
/// gain first"; ties: nearest, then lowest index). kGreedyNearest: next = nearest unvisited node
/// (ties: highest weight, then lowest index). Ignores the stop condition and the seed.
class GreedySolver final : public RouteSolver {
 public:
  explicit GreedySolver(SolverType type);
  SolverType type() const override { return type_; }
  RouteResult solve(const RouteProblem& problem, const StopCondition& stop,
                    std::uint64_t seed) const override;

 private:
  SolverType type_;
};

/// Dynamic programming over subsets (Held-Karp with the latency-to-go trick: an arc costs
/// c * (beta + weight of every node still to be reached)). Optimal for every objective;
/// throws stem::Error when the problem has more than config.max_customers customers.
class ExactSolver final : public RouteSolver {
 public:
  explicit ExactSolver(const ExactConfig& config = {});
  SolverType type() const override { return SolverType::kExact; }
  RouteResult solve(const RouteProblem& problem, const StopCondition& stop,
                    std::uint64_t seed) const override;

 private:
  ExactConfig config_;
};

}  // namespace stem::route
