// Solvers against the exact optimum, determinism, the stop condition and bad input.

#include "stem/route/solver.h"

#include <gtest/gtest.h>

#include <iostream>

#include "route_test_util.h"
#include "stem/core/error.h"

namespace stem::route {
namespace {

using test::bruteForce;
using test::isTourOf;
using test::randomProblem;

constexpr Objective kAllObjectives[] = {Objective::kWmlp, Objective::kMlp, Objective::kMlpClosed,
                                        Objective::kTspOpen, Objective::kTspClosed};

TEST(ExactSolver, EqualsBruteForceUpToEightCustomers) {
  Random rng(1);
  const auto exact = makeRouteSolver(SolverType::kExact);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = static_cast<int>(rng.uniformInt(1, 9));
    const Objective objective = kAllObjectives[trial % 5];
    const RouteProblem problem = randomProblem(rng, n, objective, trial % 3 != 0);
    const RouteResult result = exact->solve(problem, StopCondition{}, 0);
    ASSERT_TRUE(isTourOf(problem, result.order));
    EXPECT_EQ(result.status, SolveStatus::kOptimal);
    EXPECT_NEAR(result.objective, bruteForce(problem), 1e-9 * std::max(1.0, result.objective))
        << "n = " << n << " objective " << toString(objective);
    EXPECT_DOUBLE_EQ(result.objective, evaluateTour(problem, result.order));
  }
}

TEST(WmlpLnsSolver, FindsTheOptimumOnAtLeast99PercentOfSmallInstances) {
  // Acceptance criterion of issue 6: weighted, asymmetric, N <= 10, default budget (100 rounds).
  Random rng(2024);
  const auto lns = makeRouteSolver(SolverType::kLns);
  const auto exact = makeRouteSolver(SolverType::kExact);
  int optimal = 0;
  double worst_gap = 0.0;
  constexpr int kInstances = 1000;
  for (int trial = 0; trial < kInstances; ++trial) {
    const int n = static_cast<int>(rng.uniformInt(4, 11));  // up to 10 customers
    const RouteProblem problem = randomProblem(rng, n, Objective::kWmlp, true);
    const RouteResult heuristic =
        lns->solve(problem, StopCondition{}, static_cast<std::uint64_t>(trial));
    const RouteResult best = exact->solve(problem, StopCondition{}, 0);
    ASSERT_TRUE(isTourOf(problem, heuristic.order));
    ASSERT_GE(heuristic.objective, best.objective - 1e-9 * best.objective);
    if (heuristic.objective <= best.objective * (1 + 1e-9)) {
      ++optimal;
    } else {
      worst_gap = std::max(worst_gap, heuristic.objective / best.objective - 1.0);
    }
  }
  RecordProperty("optimal", optimal);
  EXPECT_GE(optimal, 990) << "worst gap " << worst_gap;
  std::cout << "LNS optimal on " << optimal << " of " << kInstances << ", worst gap " << worst_gap
            << "\n";
}

TEST(WmlpEndWeight, ExactAndLnsMinimiseLatencyPlusWeightedPathLength) {
  // f = sum w_i a_i + w_end a_last (the expected-time objective's form): the exact solver equals
  // brute force, LNS finds the optimum on small instances, and a dominant w_end gives the
  // shortest open path.
  Random rng(77);
  const auto exact = makeRouteSolver(SolverType::kExact);
  const auto lns = makeRouteSolver(SolverType::kLns);
  int lns_optimal = 0;
  constexpr int kInstances = 60;
  for (int trial = 0; trial < kInstances; ++trial) {
    const int n = static_cast<int>(rng.uniformInt(2, 9));
    RouteProblem problem = randomProblem(rng, n, Objective::kWmlp, trial % 2 == 0);
    problem.end_weight = rng.uniform(0.0, 30.0);
    const RouteResult best = exact->solve(problem, StopCondition{}, 0);
    EXPECT_NEAR(best.objective, bruteForce(problem), 1e-9 * std::max(1.0, best.objective));
    const RouteResult heuristic =
        lns->solve(problem, StopCondition{}, static_cast<std::uint64_t>(trial));
    ASSERT_TRUE(isTourOf(problem, heuristic.order));
    EXPECT_DOUBLE_EQ(heuristic.objective, evaluateTour(problem, heuristic.order));
    if (heuristic.objective <= best.objective * (1 + 1e-9)) ++lns_optimal;
  }
  EXPECT_GE(lns_optimal, kInstances - 1);

  // Two customers on either side of the start, 4 s apart: 1 is near (1 s) with weight 1, 2 is far
  // (3 s) with weight 10. The WMLP goes to 2 first (0-2-1: 10*3 + 1*7 = 37; 0-1-2: 1*1 + 10*5 =
  // 51); with w_end = 20 the path's length decides (0-1-2 is 5 s long, 0-2-1 7 s: 51 + 20*5 = 151
  // against 37 + 20*7 = 177).
  CostMatrix c(3);
  c(0, 1) = c(1, 0) = 1.0;
  c(0, 2) = c(2, 0) = 3.0;
  c(1, 2) = c(2, 1) = 4.0;
  RouteProblem two{c, {0.0, 1.0, 10.0}, Objective::kWmlp};
  EXPECT_EQ(exact->solve(two, StopCondition{}, 0).order, (std::vector<int>{0, 2, 1}));
  two.end_weight = 20.0;
  EXPECT_EQ(exact->solve(two, StopCondition{}, 0).order, (std::vector<int>{0, 1, 2}));
  EXPECT_DOUBLE_EQ(evaluateTour(two, std::vector<int>{0, 1, 2}), 151.0);
  EXPECT_EQ(lns->solve(two, StopCondition{}, 0).order, (std::vector<int>{0, 1, 2}));
}

TEST(WmlpEndWeight, RejectsNegativeOrNonFiniteValues) {
  CostMatrix c(2);
  c(0, 1) = c(1, 0) = 1.0;
  RouteProblem problem{c, {0.0, 1.0}, Objective::kWmlp};
  for (const double bad :
       {-1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    problem.end_weight = bad;
    try {
      problem.validate();
      ADD_FAILURE() << "accepted end_weight " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("RouteProblem.end_weight"), std::string::npos);
    }
  }
}

TEST(HeuristicSolvers, GapsToTheOptimumOnRandomInstances) {
  // Stated bounds at the default 100 rounds, 25 instances of 12 customers (all five objectives):
  // LNS optimal on at least 24 and within 1% on all; the TSP solver optimal on every TSP
  // objective instance; greedy only bounded below (no guarantee).
  Random rng(77);
  const auto lns = makeRouteSolver(SolverType::kLns);
  const auto tsp = makeRouteSolver(SolverType::kTsp);
  const auto greedy = makeRouteSolver(SolverType::kGreedyWeight);
  const auto nearest = makeRouteSolver(SolverType::kGreedyNearest);
  const auto exact = makeRouteSolver(SolverType::kExact);
  int lns_optimal = 0;
  for (int trial = 0; trial < 25; ++trial) {
    const Objective objective = kAllObjectives[trial % 5];
    const RouteProblem problem = randomProblem(rng, 13, objective, trial % 2 == 0);
    const double optimum = exact->solve(problem, StopCondition{}, 0).objective;
    const double tolerance = 1e-9 * optimum;
    const RouteResult by_lns = lns->solve(problem, StopCondition{}, 3);
    EXPECT_GE(by_lns.objective, optimum - tolerance);
    EXPECT_LE(by_lns.objective, optimum * 1.01) << toString(objective);
    lns_optimal += by_lns.objective <= optimum + tolerance ? 1 : 0;
    const RouteResult by_tsp = tsp->solve(problem, StopCondition{}, 3);
    if (objective == Objective::kTspOpen || objective == Objective::kTspClosed) {
      EXPECT_NEAR(by_tsp.objective, optimum, tolerance) << toString(objective);
    } else {
      EXPECT_GE(by_tsp.objective, optimum - tolerance);
    }
    for (const auto* solver : {greedy.get(), nearest.get()}) {
      const RouteResult r = solver->solve(problem, StopCondition{}, 0);
      EXPECT_TRUE(isTourOf(problem, r.order));
      EXPECT_GE(r.objective, optimum - tolerance);
      EXPECT_EQ(r.status, SolveStatus::kCompleted);
    }
  }
  EXPECT_GE(lns_optimal, 24);
}

TEST(TspSolver, MinimisesPathLengthAndReportsTheProblemsObjective) {
  Random rng(8);
  const RouteProblem problem = randomProblem(rng, 11, Objective::kWmlp, true);
  RouteProblem as_tsp = problem;
  as_tsp.objective = Objective::kTspOpen;
  const RouteResult result = makeRouteSolver(SolverType::kTsp)->solve(problem, StopCondition{}, 1);
  const RouteResult optimum =
      makeRouteSolver(SolverType::kExact)->solve(as_tsp, StopCondition{}, 0);
  EXPECT_NEAR(evaluateTour(as_tsp, result.order), optimum.objective, 1e-9 * optimum.objective);
  EXPECT_DOUBLE_EQ(result.objective, evaluateTour(problem, result.order));
}

TEST(GreedySolver, HighestWeightFirstAndNearestFirst) {
  // Start 0; node 1 near but light, node 2 far but heavy, node 3 medium.
  CostMatrix c = CostMatrix::fromRows({{0, 1, 10, 5}, {1, 0, 9, 4}, {10, 9, 0, 5}, {5, 4, 5, 0}});
  const RouteProblem problem{c, {0, 1, 9, 3}, Objective::kWmlp};
  const auto by_weight = makeRouteSolver(SolverType::kGreedyWeight)->solve(problem, {}, 0);
  EXPECT_EQ(by_weight.order, (std::vector<int>{0, 2, 3, 1}));
  const auto by_distance = makeRouteSolver(SolverType::kGreedyNearest)->solve(problem, {}, 0);
  EXPECT_EQ(by_distance.order, (std::vector<int>{0, 1, 3, 2}));
}

TEST(Solvers, DeterministicForTheSameSeed) {
  Random rng(9);
  const RouteProblem problem = randomProblem(rng, 40, Objective::kWmlp, true);
  for (SolverType type : {SolverType::kLns, SolverType::kTsp}) {
    const auto solver = makeRouteSolver(type);
    StopCondition stop;
    stop.max_rounds = 30;
    const RouteResult a = solver->solve(problem, stop, 42);
    const RouteResult b = solver->solve(problem, stop, 42);
    EXPECT_EQ(a.order, b.order) << toString(type);
    EXPECT_EQ(a.objective, b.objective);
    EXPECT_EQ(a.rounds, 30);
    EXPECT_EQ(a.status, SolveStatus::kRoundLimit);
    EXPECT_EQ(a.seed, 42u);
    ASSERT_FALSE(a.history.empty());
    EXPECT_DOUBLE_EQ(a.history.back().objective, a.objective);
    // The LNS history improves strictly; the TSP solver's records shorter paths, whose WMLP
    // objective need not decrease.
    for (std::size_t k = 1; type == SolverType::kLns && k < a.history.size(); ++k) {
      EXPECT_LT(a.history[k].objective, a.history[k - 1].objective);
    }
  }
}

TEST(Solvers, StopConditions) {
  Random rng(10);
  const RouteProblem problem = randomProblem(rng, 60, Objective::kWmlp, false);
  const auto lns = makeRouteSolver(SolverType::kLns);
  StopCondition by_time;
  by_time.max_rounds = 1 << 30;
  by_time.time_limit_ms = 30.0;
  const RouteResult timed = lns->solve(problem, by_time, 1);
  EXPECT_EQ(timed.status, SolveStatus::kTimeLimit);
  // (How many rounds fit in 30 ms depends on the machine's load: a speed question, not asserted.)
  EXPECT_TRUE(isTourOf(problem, timed.order));
  StopCondition stall;
  stall.max_rounds = 1 << 30;
  stall.max_rounds_without_improvement = 15;
  const RouteResult stalled = lns->solve(problem, stall, 1);
  EXPECT_EQ(stalled.status, SolveStatus::kNoImprovement);
  StopCondition none;
  none.max_rounds = 0;
  const RouteResult initial = lns->solve(problem, none, 1);
  EXPECT_EQ(initial.rounds, 0);
  EXPECT_TRUE(isTourOf(problem, initial.order));
}

TEST(Solvers, TrivialSizes) {
  for (SolverType type : {SolverType::kLns, SolverType::kTsp, SolverType::kGreedyWeight,
                          SolverType::kGreedyNearest, SolverType::kExact}) {
    const auto solver = makeRouteSolver(type);
    const RouteProblem one{CostMatrix(1), {0.0}, Objective::kWmlp};
    const RouteResult r1 = solver->solve(one, {}, 0);
    EXPECT_EQ(r1.order, std::vector<int>{0});
    EXPECT_EQ(r1.objective, 0.0);
    const RouteProblem two{CostMatrix::fromRows({{0, 2}, {3, 0}}), {0, 5}, Objective::kMlpClosed};
    const RouteResult r2 = solver->solve(two, {}, 0);
    EXPECT_EQ(r2.order, (std::vector<int>{0, 1}));
    EXPECT_EQ(r2.objective, 2.0 + 5.0);  // arrival at 1, then arrival back at 0
  }
}

TEST(BadInput, ClearErrors) {
  const auto lns = makeRouteSolver(SolverType::kLns);
  auto message = [&](const RouteProblem& problem) {
    try {
      lns->solve(problem, {}, 0);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THROW(CostMatrix::fromRows({{0, 1}, {1}}), Error);
  EXPECT_THROW(CostMatrix(2, std::vector<double>{1, 2, 3}), Error);
  EXPECT_NE(message(RouteProblem{CostMatrix(0), {}, Objective::kMlp}).find("at least"),
            std::string::npos);
  CostMatrix nan_costs(3, 1.0);
  nan_costs(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message(RouteProblem{nan_costs, {0, 1, 1}, Objective::kWmlp}).find("cost(1, 2)"),
            std::string::npos);
  CostMatrix negative(3, 1.0);
  negative(2, 0) = -1.0;
  EXPECT_NE(
      message(RouteProblem{negative, {0, 1, 1}, Objective::kWmlp}).find("must be finite and >= 0"),
      std::string::npos);
  EXPECT_NE(
      message(RouteProblem{CostMatrix(3, 1.0), {0, -1, 1}, Objective::kWmlp}).find("weights[1]"),
      std::string::npos);
  EXPECT_NE(
      message(RouteProblem{CostMatrix(3, 1.0), {0, 1}, Objective::kWmlp}).find("weights: size"),
      std::string::npos);
  EXPECT_NE(message(RouteProblem{CostMatrix(3, 1.0),
                                 {0, 1, std::numeric_limits<double>::infinity()},
                                 Objective::kWmlp})
                .find("weights[2]"),
            std::string::npos);

  Random rng(3);
  const RouteProblem big = randomProblem(rng, 30, Objective::kWmlp, false);
  EXPECT_THROW(makeRouteSolver(SolverType::kExact)->solve(big, {}, 0), Error);
  StopCondition bad_stop;
  bad_stop.time_limit_ms = -1;
  EXPECT_THROW(lns->solve(big, bad_stop, 0), Error);
  RouteSolverConfig bad_config;
  bad_config.lns.max_destroy_fraction = 1.5;
  EXPECT_THROW(makeRouteSolver(SolverType::kLns, bad_config), Error);
  EXPECT_THROW(parseSolverType("lkh"), Error);
  EXPECT_THROW(parseObjective("latency"), Error);
  EXPECT_EQ(parseObjective("mlp-closed"), Objective::kMlpClosed);
  EXPECT_EQ(parseSolverType("greedy-nearest"), SolverType::kGreedyNearest);

  const RouteProblem three{CostMatrix(3, 1.0), {0, 1, 1}, Objective::kWmlp};
  EXPECT_THROW(evaluateTour(three, std::vector<int>{1, 0, 2}), Error);
  EXPECT_THROW(evaluateTour(three, std::vector<int>{0, 1, 1}), Error);
  EXPECT_THROW(evaluateTour(three, std::vector<int>{0, 1}), Error);
  EXPECT_THROW(evaluateTour(three, std::vector<int>{0, 1, 3}), Error);
}

}  // namespace
}  // namespace stem::route
