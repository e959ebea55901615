// Differential test: every move's O(1) predicted objective equals the objective recomputed the
// obvious way (evaluateTour) after applying the move, for all objectives, asymmetric costs.

#include "stem/route/route_state.h"

#include <gtest/gtest.h>

#include "route_test_util.h"
#include "stem/route/local_search.h"
#include "stem/route/solver_common.h"

namespace stem::route {
namespace {

double recomputed(const RouteProblem& problem, const SearchInstance& instance,
                  const RouteState& state) {
  return evaluateTour(problem, detail::orderOf(instance, state.route()));
}

void expectNear(double predicted, double actual) {
  EXPECT_NEAR(predicted, actual, 1e-9 * std::max(1.0, std::abs(actual)));
}

class MoveDelta : public ::testing::TestWithParam<Objective> {};

TEST_P(MoveDelta, PredictedObjectiveEqualsRecomputed) {
  Random rng(11);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = static_cast<int>(rng.uniformInt(4, 14));
    const RouteProblem problem = test::randomProblem(rng, n, GetParam(), trial % 2 == 0);
    const SearchInstance instance(problem);
    RouteState state(instance);
    std::vector<int> customers(static_cast<std::size_t>(n - 1));
    std::iota(customers.begin(), customers.end(), 1);
    std::shuffle(customers.begin(), customers.end(), rng.engine());
    std::vector<int> route{0};
    route.insert(route.end(), customers.begin(), customers.end());
    if (instance.closed()) route.push_back(n);
    state.assign(route);
    expectNear(state.objective(), recomputed(problem, instance, state));
    for (int move = 0; move < 30; ++move) {
      const int last = state.lastMovable();
      const int kind = static_cast<int>(rng.uniformInt(0, 3));
      double predicted = 0.0;
      if (kind == 0) {
        const int i = static_cast<int>(rng.uniformInt(1, last - 1));
        const int j = static_cast<int>(rng.uniformInt(i + 1, last));
        predicted = state.evalTwoOpt(i, j);
        state.applyTwoOpt(i, j);
      } else if (kind == 1) {
        const int len = static_cast<int>(rng.uniformInt(1, std::min(3, last - 1)));
        const int i = static_cast<int>(rng.uniformInt(1, last - len + 1));
        std::vector<int> targets;
        for (int p = 0; p <= last; ++p) {
          if (p < i - 1 || p > i + len - 1) targets.push_back(p);
        }
        if (targets.empty()) continue;
        const int p = targets[static_cast<std::size_t>(
            rng.uniformInt(0, static_cast<std::int64_t>(targets.size()) - 1))];
        const bool reverse = rng.bernoulli(0.5);
        predicted = state.evalOrOpt(i, len, p, reverse);
        state.applyOrOpt(i, len, p, reverse);
      } else if (kind == 2) {
        const int i = static_cast<int>(rng.uniformInt(1, last - 1));
        const int j = static_cast<int>(rng.uniformInt(i + 1, last));
        predicted = state.evalSwap(i, j);
        state.applySwap(i, j);
      } else {
        // Remove one node and reinsert it at a random position.
        const int i = static_cast<int>(rng.uniformInt(1, last));
        const int v = state.route()[static_cast<std::size_t>(i)];
        state.removePositions({i});
        const int p = static_cast<int>(rng.uniformInt(0, state.lastMovable()));
        predicted = state.evalInsert(v, p);
        state.applyInsert(v, p);
      }
      expectNear(predicted, recomputed(problem, instance, state));
      expectNear(state.objective(), recomputed(problem, instance, state));
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

INSTANTIATE_TEST_SUITE_P(AllObjectives, MoveDelta, ::testing::ValuesIn(test::kAllObjectives),
                         test::objectiveName);

TEST(LocalSearch, ReachesALocalOptimumThatNoSingleMoveImproves) {
  Random rng(5);
  const RouteProblem problem = test::randomProblem(rng, 12, Objective::kWmlp, true);
  const SearchInstance instance(problem);
  RouteState state(instance);
  std::vector<int> nodes(11);
  std::iota(nodes.begin(), nodes.end(), 1);
  cheapestInsertion(state, nodes);
  const double after = localSearch(state, rng, LocalSearchOptions{});
  for (int i = 1; i < state.lastMovable(); ++i) {
    for (int j = i + 1; j <= state.lastMovable(); ++j) {
      EXPECT_FALSE(improves(state.evalTwoOpt(i, j), after));
      EXPECT_FALSE(improves(state.evalSwap(i, j), after));
    }
  }
  for (int len = 1; len <= 3; ++len) {
    for (int i = 1; i + len - 1 <= state.lastMovable(); ++i) {
      for (int p = 0; p <= state.lastMovable(); ++p) {
        if (p >= i - 1 && p <= i + len - 1) continue;
        EXPECT_FALSE(improves(state.evalOrOpt(i, len, p, false), after));
        EXPECT_FALSE(improves(state.evalOrOpt(i, len, p, true), after));
      }
    }
  }
}

}  // namespace
}  // namespace stem::route
