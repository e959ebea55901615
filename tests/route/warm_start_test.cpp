// Warm starts (RouteProblem::initial_order, warmStartOrder) and the time budget of the LNS.

#include <gtest/gtest.h>

#include <limits>
#include <numeric>
#include <string>

#include "route_test_util.h"
#include "stem/core/error.h"
#include "stem/route/solver.h"

namespace stem::route {
namespace {

using test::isTourOf;
using test::randomProblem;

std::string errorOf(const RouteProblem& problem) {
  try {
    problem.validate();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(WarmStart, BadInitialOrderNamesTheField) {
  RouteProblem problem{CostMatrix(4, 1.0), {0, 1, 1, 1}, Objective::kWmlp};
  problem.initial_order = {0, 2, 4};
  EXPECT_NE(errorOf(problem).find("RouteProblem.initial_order[2] = 4: must be a node in [0, 3]"),
            std::string::npos)
      << errorOf(problem);
  problem.initial_order = {3, -1};
  EXPECT_NE(errorOf(problem).find("initial_order[1] = -1"), std::string::npos);
  problem.initial_order = {2, 1, 2};
  EXPECT_NE(errorOf(problem).find("initial_order[2] = 2: node listed twice"), std::string::npos);
  problem.initial_order = {2, 0, 1};
  EXPECT_NE(errorOf(problem).find("initial_order[1] = 0: the start node 0 may only come first"),
            std::string::npos);
  problem.initial_order = {0, 3, 1};
  EXPECT_EQ(errorOf(problem), "no error");
  problem.initial_order = {3};
  EXPECT_EQ(errorOf(problem), "no error");
  problem.initial_order = {0, 3, 3};
  EXPECT_THROW(makeRouteSolver(SolverType::kLns)->solve(problem, {}, 1), Error);
}

TEST(WarmStart, OrderMapping) {
  // Previous nodes 0..5; 2 and 4 are gone, the others renumbered; current node 4 is new.
  const std::vector<int> current_of{0, 3, -1, 1, -1, 2};
  EXPECT_EQ(warmStartOrder(std::vector<int>{0, 5, 2, 1, 4, 3}, current_of),
            (std::vector<int>{0, 2, 3, 1}));
  EXPECT_EQ(warmStartOrder(std::vector<int>{3, 1}, current_of), (std::vector<int>{0, 1, 3}));
  EXPECT_THROW(warmStartOrder(std::vector<int>{0, 6}, current_of), Error);
  EXPECT_THROW(warmStartOrder(std::vector<int>{0, 1, 5}, std::vector<int>{0, 2, -1, -1, -1, 2}),
               Error);
}

TEST(WarmStart, FromAGoodOrderNeverEndsWorse) {
  const auto lns = makeRouteSolver(SolverType::kLns);
  Random rng(41);
  for (Objective objective : {Objective::kWmlp, Objective::kMlpClosed, Objective::kTspOpen}) {
    for (int trial = 0; trial < 4; ++trial) {
      RouteProblem problem = randomProblem(rng, 40, objective, trial % 2 == 1);
      StopCondition long_run;
      long_run.max_rounds = 400;
      const RouteResult cold = lns->solve(problem, long_run, 3);
      problem.initial_order = cold.order;
      StopCondition short_run;
      short_run.max_rounds = 5;
      const RouteResult warm = lns->solve(problem, short_run, 4);
      ASSERT_TRUE(isTourOf(problem, warm.order));
      EXPECT_LE(warm.objective, cold.objective) << toString(objective) << " trial " << trial;
      // The warm start's first tour (prefix-sum objective, rounding apart) is already that good.
      EXPECT_LE(warm.history.front().objective, cold.objective * (1.0 + 1e-12));
    }
  }
}

TEST(WarmStart, PartialOrdersGiveValidToursAndAreUsed) {
  const auto lns = makeRouteSolver(SolverType::kLns);
  Random rng(43);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = static_cast<int>(rng.uniformInt(5, 60));
    RouteProblem problem = randomProblem(rng, n, Objective::kWmlp, trial % 2 == 0);
    std::vector<int> customers(static_cast<std::size_t>(n - 1));
    std::iota(customers.begin(), customers.end(), 1);
    std::shuffle(customers.begin(), customers.end(), rng.engine());
    customers.resize(static_cast<std::size_t>(rng.uniformInt(0, n - 1)));  // some nodes missing
    problem.initial_order = customers;
    if (trial % 3 == 0) problem.initial_order.insert(problem.initial_order.begin(), 0);
    StopCondition stop;
    stop.max_rounds = 3;
    const RouteResult a = lns->solve(problem, stop, 9);
    ASSERT_TRUE(isTourOf(problem, a.order)) << "trial " << trial;
    EXPECT_EQ(a.objective, evaluateTour(problem, a.order));
    // Deterministic, and the hint matters: with no rounds the result is the local optimum reached
    // from the hint, the same as a warm start from that result.
    const RouteResult b = lns->solve(problem, stop, 9);
    EXPECT_EQ(a.order, b.order);
    StopCondition no_rounds;
    no_rounds.max_rounds = 0;
    const RouteResult start = lns->solve(problem, no_rounds, 9);
    EXPECT_EQ(start.rounds, 0);
    EXPECT_EQ(start.history.size(), 1u);
    EXPECT_LE(a.objective, start.objective);
  }
}

TEST(WarmStart, EmptyHintIsTheColdStart) {
  const auto lns = makeRouteSolver(SolverType::kLns);
  Random rng(47);
  RouteProblem problem = randomProblem(rng, 30, Objective::kWmlp, true);
  const RouteResult cold = lns->solve(problem, {}, 5);
  problem.initial_order = {};
  EXPECT_EQ(lns->solve(problem, {}, 5).order, cold.order);
  // A hint changes the start (a random full order is far from the cheapest insertion tour).
  problem.initial_order.resize(29);
  std::iota(problem.initial_order.begin(), problem.initial_order.end(), 1);
  std::shuffle(problem.initial_order.begin(), problem.initial_order.end(), rng.engine());
  StopCondition no_rounds;
  no_rounds.max_rounds = 0;
  RouteProblem cold_problem = problem;
  cold_problem.initial_order.clear();
  EXPECT_NE(lns->solve(problem, no_rounds, 5).history.front().objective,
            lns->solve(cold_problem, no_rounds, 5).history.front().objective);
}

TEST(TimeBudget, StopsTheLnsWithTheTimeLimitStatus) {
  Random rng(53);
  const RouteProblem problem = randomProblem(rng, 120, Objective::kWmlp, false);
  StopCondition stop;
  stop.max_rounds = std::numeric_limits<int>::max();
  stop.time_limit_ms = 15.0;
  const RouteResult result = makeRouteSolver(SolverType::kLns)->solve(problem, stop, 1);
  EXPECT_EQ(result.status, SolveStatus::kTimeLimit);
  EXPECT_GE(result.time_ms, 15.0);
  EXPECT_LT(result.rounds, std::numeric_limits<int>::max());
  EXPECT_TRUE(isTourOf(problem, result.order));
}

}  // namespace
}  // namespace stem::route
