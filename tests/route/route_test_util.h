#pragma once
// Fixed-seed generators and reusable checks for the route solver tests.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "stem/core/random.h"
#include "stem/route/problem.h"

namespace stem::route::test {

/// Random problem: n nodes at random 3D points in a 20 m cube; costs = distance / speed plus,
/// when `asymmetric`, a random per-arc surcharge in [0, 2) s (yaw / climb asymmetry); weights
/// uniform in [0, 10) with some zeros.
inline RouteProblem randomProblem(Random& rng, int n, Objective objective, bool asymmetric) {
  std::vector<std::array<double, 3>> p(static_cast<std::size_t>(n));
  for (auto& q : p) q = {rng.uniform(0, 20), rng.uniform(0, 20), rng.uniform(0, 5)};
  CostMatrix c(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const auto& a = p[static_cast<std::size_t>(i)];
      const auto& b = p[static_cast<std::size_t>(j)];
      double d = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                           (a[2] - b[2]) * (a[2] - b[2])) /
                 1.5;
      if (asymmetric) d += rng.uniform(0.0, 2.0);
      c(i, j) = d;
    }
  }
  std::vector<double> w(static_cast<std::size_t>(n), 0.0);
  for (int i = 1; i < n; ++i)
    w[static_cast<std::size_t>(i)] = rng.bernoulli(0.1) ? 0.0 : rng.uniform(0, 10);
  return RouteProblem{c, w, objective};
}

/// Minimum over all orders starting at node 0 (n <= 9).
inline double bruteForce(const RouteProblem& problem) {
  std::vector<int> order(static_cast<std::size_t>(problem.numNodes()));
  std::iota(order.begin(), order.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    best = std::min(best, evaluateTour(problem, order));
  } while (std::next_permutation(order.begin() + 1, order.end()));
  return best;
}

/// "The tour is a permutation of 0..n-1 starting at node 0."
inline ::testing::AssertionResult isTourOf(const RouteProblem& problem,
                                           const std::vector<int>& order) {
  try {
    checkTour(problem, order);
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << e.what();
  }
  return ::testing::AssertionSuccess();
}

/// Every objective, for value-parameterised tests:
/// INSTANTIATE_TEST_SUITE_P(All, Suite, ::testing::ValuesIn(kAllObjectives), objectiveName).
inline constexpr Objective kAllObjectives[] = {Objective::kWmlp, Objective::kMlp,
                                               Objective::kMlpClosed, Objective::kTspOpen,
                                               Objective::kTspClosed};

/// The test name of an objective parameter ("mlp_closed").
inline std::string objectiveName(const ::testing::TestParamInfo<Objective>& info) {
  std::string name(toString(info.param));
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

inline std::string dataPath(const std::string& file) {
  return std::string(STEM_TEST_DATA_DIR) + "/tsplib/" + file;
}

}  // namespace stem::route::test
