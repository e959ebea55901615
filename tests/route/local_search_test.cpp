// Differential tests of the local search kernels: the hoisted scans of local_search.cpp must make
// exactly the choices of the obvious implementation below, which calls RouteState::eval* for every
// candidate (same order, same tie-breaking, same random draws). Bit-identical routes are what keep
// the planner's episodes unchanged by a speed-up.

#include "stem/route/local_search.h"

#include <gtest/gtest.h>

#include <limits>
#include <numeric>

#include "route_test_util.h"

namespace stem::route {
namespace {

struct Move {
  double objective = std::numeric_limits<double>::infinity();
  int kind = -1, a = 0, b = 0, c = 0;
  bool reverse = false;
};

void consider(Move& best, double objective, int kind, int a, int b, int c, bool reverse) {
  if (objective < best.objective) best = Move{objective, kind, a, b, c, reverse};
}

std::vector<int> positions(const RouteState& state) {
  std::vector<int> at(static_cast<std::size_t>(state.size()) + 2, -1);
  for (int k = 0; k < state.size(); ++k) at[static_cast<std::size_t>(state.route()[k])] = k;
  return at;
}

/// The best move of neighbourhood `kind` (0 2-opt, 1..3 or-opt of that length, 4 swap) by
/// evaluating every candidate with RouteState::eval*.
Move obviousBest(const RouteState& state, int kind, const LocalSearchOptions& options) {
  Move best;
  const int last = state.lastMovable();
  if (kind == 0 || kind == 4) {
    for (int i = 1; i < last; ++i) {
      for (int j = i + 1; j <= last; ++j) {
        consider(best, kind == 0 ? state.evalTwoOpt(i, j) : state.evalSwap(i, j), kind, i, j, 0,
                 false);
      }
    }
    return best;
  }
  const int len = kind;
  const std::vector<int> at = positions(state);
  auto try_move = [&](int i, int p, bool reverse) {
    if (p < 0 || p > last || (p >= i - 1 && p <= i + len - 1) || (reverse && len == 1)) return;
    consider(best, state.evalOrOpt(i, len, p, reverse), kind, i, len, p, reverse);
  };
  for (int i = 1; i + len - 1 <= last; ++i) {
    if (options.neighbours == nullptr) {
      for (int p = 0; p <= last; ++p) {
        try_move(i, p, false);
        try_move(i, p, true);
      }
      continue;
    }
    for (int u : (*options.neighbours)[static_cast<std::size_t>(state.route()[i])]) {
      const int q = at[static_cast<std::size_t>(u)];
      if (q < 0) continue;
      try_move(i, q, false);
      try_move(i, q - 1, true);
    }
    for (int u : (*options.neighbours)[static_cast<std::size_t>(state.route()[i + len - 1])]) {
      const int q = at[static_cast<std::size_t>(u)];
      if (q < 0) continue;
      try_move(i, q - 1, false);
      try_move(i, q, true);
    }
  }
  return best;
}

/// localSearch written the obvious way (full 2-opt, as the LNS uses it).
double obviousLocalSearch(RouteState& state, Random& rng, const LocalSearchOptions& options) {
  if (state.lastMovable() < 2) return state.objective();
  std::vector<int> all{0};
  if (options.or_opt) all.insert(all.end(), {1, 2, 3});
  if (options.swap) all.push_back(4);
  std::vector<int> remaining = all;
  while (!remaining.empty()) {
    const auto k = static_cast<std::size_t>(
        rng.uniformInt(0, static_cast<std::int64_t>(remaining.size()) - 1));
    const Move move = obviousBest(state, remaining[k], options);
    if (!improves(move.objective, state.objective())) {
      remaining.erase(remaining.begin() + static_cast<std::ptrdiff_t>(k));
      continue;
    }
    if (move.kind == 0) state.applyTwoOpt(move.a, move.b);
    if (move.kind == 4) state.applySwap(move.a, move.b);
    if (move.kind >= 1 && move.kind <= 3) state.applyOrOpt(move.a, move.b, move.c, move.reverse);
    remaining = all;
  }
  return state.objective();
}

void obviousCheapestInsertion(RouteState& state, std::vector<int> nodes, Random* rng,
                              double noise) {
  while (!nodes.empty()) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_node = 0;
    int best_position = 0;
    const double base = state.objective();
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      for (int p = 0; p <= state.lastMovable(); ++p) {
        double objective = state.evalInsert(nodes[k], p);
        if (rng != nullptr && noise > 0.0)
          objective = base + (objective - base) * rng->uniform(1.0 - noise, 1.0 + noise);
        if (objective < best) {
          best = objective;
          best_node = k;
          best_position = p;
        }
      }
    }
    state.applyInsert(nodes[best_node], best_position);
    nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(best_node));
  }
}

class SameChoices : public ::testing::TestWithParam<Objective> {};

TEST_P(SameChoices, InsertionAndDescentMatchTheObviousImplementation) {
  Random rng(23);
  for (int trial = 0; trial < 24; ++trial) {
    const int n = static_cast<int>(rng.uniformInt(4, 40));
    const RouteProblem problem = test::randomProblem(rng, n, GetParam(), trial % 2 == 1);
    const SearchInstance instance(problem);
    const auto neighbours = instance.nearestNeighbours(5);
    LocalSearchOptions options;
    options.or_opt = trial % 5 != 4;
    options.swap = trial % 3 != 2;
    if (trial % 4 != 0) {
      options.neighbours = &neighbours;
      options.full_two_opt = true;
    }
    std::vector<int> nodes(static_cast<std::size_t>(n - 1));
    std::iota(nodes.begin(), nodes.end(), 1);
    std::shuffle(nodes.begin(), nodes.end(), rng.engine());
    const double noise = trial % 3 == 0 ? 0.0 : 0.3;

    RouteState fast(instance), obvious(instance);
    Random rng_fast(trial), rng_obvious(trial);
    cheapestInsertion(fast, nodes, &rng_fast, noise);
    obviousCheapestInsertion(obvious, nodes, &rng_obvious, noise);
    ASSERT_EQ(fast.route(), obvious.route()) << "insertion, trial " << trial;

    const double fast_objective = localSearch(fast, rng_fast, options);
    const double obvious_objective = obviousLocalSearch(obvious, rng_obvious, options);
    ASSERT_EQ(fast.route(), obvious.route()) << "descent, trial " << trial;
    EXPECT_EQ(fast_objective, obvious_objective);
    EXPECT_EQ(rng_fast.uniform(), rng_obvious.uniform()) << "same number of random draws";
  }
}

INSTANTIATE_TEST_SUITE_P(AllObjectives, SameChoices, ::testing::ValuesIn(test::kAllObjectives),
                         test::objectiveName);

}  // namespace
}  // namespace stem::route
