#include "stem/route/local_refinement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "stem/core/error.h"
#include "stem/core/random.h"

namespace stem::route {
namespace {

RefinementViewpoint vp(double x, double y, double gain, double yaw = 0.0, double z = 1.0) {
  return RefinementViewpoint{Vec3(x, y, z), yaw, gain};
}

RefinementStart startAt(double x, double y, double yaw = 0.0) {
  RefinementStart s;
  s.position_W = Vec3(x, y, 1.0);
  s.yaw_rad = yaw;
  return s;
}

void expectErrorContaining(const std::function<void()>& f, const std::string& text) {
  try {
    f();
    ADD_FAILURE() << "no stem::Error containing '" << text << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

TEST(LocalRefinementConfig, DefaultsAreTheOriginalStemValues) {
  const LocalRefinementConfig c;
  EXPECT_EQ(c.max_clusters, 7);
  EXPECT_DOUBLE_EQ(c.radius_m, 3.0);
  EXPECT_EQ(c.max_viewpoints, 15);
  EXPECT_DOUBLE_EQ(c.max_decay, 0.8);
  EXPECT_DOUBLE_EQ(c.limits.max_speed_m_s, 0.5);
  EXPECT_DOUBLE_EQ(c.limits.max_yaw_rate_rad_s, 0.7);
  EXPECT_NO_THROW(c.validate());
}

TEST(LocalRefinementConfig, RejectsBadValuesNamingTheField) {
  const auto bad = [](auto mutate, const std::string& field) {
    LocalRefinementConfig c;
    mutate(c);
    expectErrorContaining([&] { c.validate(); }, "LocalRefinementConfig." + field);
  };
  bad([](auto& c) { c.max_clusters = 0; }, "max_clusters");
  bad([](auto& c) { c.radius_m = 0.0; }, "radius_m");
  bad([](auto& c) { c.radius_m = std::numeric_limits<double>::quiet_NaN(); }, "radius_m");
  bad([](auto& c) { c.max_viewpoints = 0; }, "max_viewpoints");
  bad([](auto& c) { c.max_decay = 1.5; }, "max_decay");
  bad([](auto& c) { c.min_distance_m = -1.0; }, "min_distance_m");
  bad([](auto& c) { c.limits.max_speed_m_s = 0.0; }, "limits.max_speed_m_s");
  bad([](auto& c) { c.limits.max_yaw_rate_rad_s = std::numeric_limits<double>::infinity(); },
      "limits.max_yaw_rate_rad_s");
  bad([](auto& c) { c.direction_weight_s_per_rad = -0.1; }, "direction_weight_s_per_rad");
}

TEST(LocalRefinement, EdgeCostIsMaxOfTranslationAndYawTime) {
  const LocalRefinementConfig c;
  // 1 m at 0.5 m/s = 2 s; 90 deg at 0.7 rad/s = 2.244 s.
  EXPECT_NEAR(refinementEdgeCost(c, Vec3::Zero(), 0.0, Vec3(1, 0, 0), kPi / 2, 1.0),
              (kPi / 2) / 0.7, 1e-12);
  EXPECT_NEAR(refinementEdgeCost(c, Vec3::Zero(), 0.0, Vec3(1, 0, 0), 0.1, 1.0), 2.0, 1e-12);
  // Yaw differences are wrapped: 3.0 -> -3.0 is 2 pi - 6 = 0.283 rad.
  EXPECT_NEAR(refinementEdgeCost(c, Vec3::Zero(), 3.0, Vec3::Zero(), -3.0, 0.0),
              (2 * kPi - 6.0) / 0.7, 1e-12);
  // Direction term: velocity along +x, target along +y: + 1.5 * pi/2 when enabled.
  LocalRefinementConfig d;
  d.velocity_direction_term = true;
  EXPECT_NEAR(refinementEdgeCost(d, Vec3::Zero(), 0.0, Vec3(0, 1, 0), 0.0, 1.0, Vec3(0.4, 0, 0)),
              2.0 + 1.5 * kPi / 2, 1e-12);
  EXPECT_NEAR(refinementEdgeCost(c, Vec3::Zero(), 0.0, Vec3(0, 1, 0), 0.0, 1.0, Vec3(0.4, 0, 0)),
              2.0, 1e-12);
}

TEST(LocalRefinement, LayeredPathPrefersTheViewpointThatShortensTheWholeWindow) {
  // Cluster A has a higher-gain viewpoint a0 at (1, 1) and a1 at (1, -1), both 1.414 m from the
  // start; the last cluster B keeps only its best b0 at (2, -2). Through a1 the window costs
  // 2 * 1.414 / 0.5 = 5.657 s, through a0 1.414 / 0.5 + 3.162 / 0.5 = 9.153 s.
  std::vector<RefinementCluster> tour(2);
  tour[0].viewpoints = {vp(1, 1, 10), vp(1, -1, 9)};
  tour[1].viewpoints = {vp(2, 2, 5), vp(2, -2, 10)};
  const RefinementResult r = refineLocalTour(startAt(0, 0), tour);
  EXPECT_EQ(r.status, RefinementStatus::kRefined);
  EXPECT_EQ(r.window, 2);
  ASSERT_EQ(r.chosen.size(), 2u);
  EXPECT_EQ(r.chosen[0], 1);
  EXPECT_EQ(r.chosen[1], 1);  // B's best (gain 10) is its second input viewpoint
  EXPECT_NEAR(r.cost_s, 4.0 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(r.goal.position_W, Vec3(1, -1, 1));
  ASSERT_EQ(r.candidates.size(), 2u);
  EXPECT_EQ(r.candidates[0], (std::vector<int>{0, 1}));
  EXPECT_EQ(r.candidates[1], (std::vector<int>{1}));  // the last layer keeps its best only
}

TEST(LocalRefinement, YawTimeCanDecideTheChoice) {
  // Both A viewpoints are equally far; a0 faces away from B's yaw (pi), a1 matches it.
  std::vector<RefinementCluster> tour(2);
  tour[0].viewpoints = {vp(1, 0, 10, 0.0), vp(1, 0.2, 10, kPi)};
  tour[1].viewpoints = {vp(1.5, 0, 10, kPi)};
  const RefinementResult with_turn = refineLocalTour(startAt(0, 0, kPi), tour);
  EXPECT_EQ(with_turn.chosen[0], 1);
  // Start facing pi: a1 costs max(1.02/0.5, 0) = 2.040 s then max(0.539/0.5, 0) = 1.077 s.
  EXPECT_NEAR(with_turn.cost_s, std::hypot(1.0, 0.2) / 0.5 + std::hypot(0.5, 0.2) / 0.5, 1e-12);
}

TEST(LocalRefinement, WindowStopsAfterTheFirstFarClusterOnceTwoAreTaken) {
  LocalRefinementConfig c;
  std::vector<RefinementCluster> tour(5);
  tour[0].viewpoints = {vp(5, 0, 10)};  // far, but only 1 taken: continue
  tour[1].viewpoints = {vp(1, 0, 10)};
  tour[2].viewpoints = {vp(4, 0, 10)};  // far with 3 taken: stop after it
  tour[3].viewpoints = {vp(1, 1, 10)};
  tour[4].viewpoints = {vp(1, 2, 10)};
  EXPECT_EQ(refineLocalTour(startAt(0, 0), tour, c).window, 3);
  tour[2].viewpoints = {vp(2, 0, 10)};
  EXPECT_EQ(refineLocalTour(startAt(0, 0), tour, c).window, 5);
  // The far test uses the best viewpoint at >= min_distance_m: cluster 1's best is within 0.5 m,
  // its next one (gain 9) is 3.5 m away, so the window stops after cluster 1.
  tour[1].viewpoints = {vp(0.3, 0, 10), vp(3.5, 0, 9)};
  EXPECT_EQ(refineLocalTour(startAt(0, 0), tour, c).window, 2);
}

TEST(LocalRefinement, WindowIsCappedAtMaxClusters) {
  std::vector<RefinementCluster> tour(10);
  for (int k = 0; k < 10; ++k) tour[static_cast<std::size_t>(k)].viewpoints = {vp(1, 0.1 * k, 1)};
  EXPECT_EQ(refineLocalTour(startAt(0, 0), tour).window, 7);
  LocalRefinementConfig c;
  c.max_clusters = 3;
  const RefinementResult r = refineLocalTour(startAt(0, 0), tour, c);
  EXPECT_EQ(r.window, 3);
  EXPECT_EQ(r.chosen.size(), 3u);
}

TEST(LocalRefinement, CandidatesFollowTheDecayDistanceAndCountRules) {
  // Gains (input order) 8.5, 10, 7, 9, 8: sorted 10, 9, 8.5, 8, 7; threshold 0.8 * 10 = 8 stops at
  // the 8 (<= 8). Viewpoint 3 (gain 9) lies within 0.5 m of the start: skipped.
  std::vector<RefinementCluster> tour(2);
  tour[0].viewpoints = {vp(1, 0, 8.5), vp(1, 1, 10), vp(2, 0, 7), vp(0.2, 0, 9), vp(1, 2, 8)};
  tour[1].viewpoints = {vp(3, 0, 1)};
  RefinementResult r = refineLocalTour(startAt(0, 0), tour);
  EXPECT_EQ(r.candidates[0], (std::vector<int>{1, 0}));
  // All within min distance: the pass without the filter applies.
  LocalRefinementConfig c;
  c.min_distance_m = 10.0;
  r = refineLocalTour(startAt(0, 0), tour, c);
  EXPECT_EQ(r.candidates[0], (std::vector<int>{1, 3, 0}));
  // Count cap.
  c.max_viewpoints = 2;
  r = refineLocalTour(startAt(0, 0), tour, c);
  EXPECT_EQ(r.candidates[0], (std::vector<int>{1, 3}));
  // max_decay 0 keeps everything with a positive gain, at most max_viewpoints.
  c = LocalRefinementConfig{};
  c.max_decay = 0.0;
  r = refineLocalTour(startAt(0, 0), tour, c);
  EXPECT_EQ(r.candidates[0], (std::vector<int>{1, 0, 4, 2}));
  // Zero gains: the best (first) is still a candidate.
  tour[0].viewpoints = {vp(1, 0, 0), vp(2, 0, 0)};
  r = refineLocalTour(startAt(0, 0), tour);
  EXPECT_EQ(r.candidates[0], (std::vector<int>{0}));
}

TEST(LocalRefinement, SingleClusterTakesTheCheapestCandidateFromTheStart) {
  std::vector<RefinementCluster> tour(1);
  tour[0].viewpoints = {vp(2.5, 0, 10), vp(1.0, 0, 9), vp(0.6, 0, 5)};
  const RefinementResult r = refineLocalTour(startAt(0, 0), tour);
  EXPECT_EQ(r.status, RefinementStatus::kSingleCluster);
  EXPECT_EQ(r.window, 1);
  EXPECT_EQ(r.candidates[0], (std::vector<int>{0, 1}));  // gain 5 <= 8 is not a candidate
  EXPECT_EQ(r.chosen, (std::vector<int>{1}));
  EXPECT_NEAR(r.cost_s, 2.0, 1e-12);
  EXPECT_EQ(toString(r.status), "single-cluster");
}

TEST(LocalRefinement, VelocityDirectionTermPrefersTheViewpointAhead) {
  std::vector<RefinementCluster> tour(2);
  tour[0].viewpoints = {vp(-1, 0, 10), vp(1, 0, 10)};  // behind first, ahead second
  tour[1].viewpoints = {vp(0, 3, 10)};                 // equidistant from both
  RefinementStart s = startAt(0, 0);
  s.velocity_W = Vec3(0.5, 0, 0);
  EXPECT_EQ(refineLocalTour(s, tour).chosen[0], 0);  // off: tie, lower index
  LocalRefinementConfig c;
  c.velocity_direction_term = true;
  const RefinementResult r = refineLocalTour(s, tour, c);
  EXPECT_EQ(r.chosen[0], 1);
  EXPECT_NEAR(r.cost_s, 1.0 / 0.5 + std::hypot(1.0, 3.0) / 0.5, 1e-12);
}

TEST(LocalRefinement, PathLengthFunctionReplacesStraightLines) {
  std::vector<RefinementCluster> tour(2);
  tour[0].viewpoints = {vp(1, 1, 10), vp(1, -1, 9)};
  tour[1].viewpoints = {vp(2, -2, 10)};
  // A wall makes every path into the y < 0 half 10 m longer.
  const PathLengthFn around = [](const Vec3& a, const Vec3& b) {
    return (b - a).norm() + ((a.y() >= 0) != (b.y() >= 0) ? 10.0 : 0.0);
  };
  EXPECT_EQ(refineLocalTour(startAt(0, 0), tour).chosen[0], 1);
  const RefinementResult r = refineLocalTour(startAt(0, 0), tour, {}, around);
  // Through a0: 1.414 + (3.162 + 10); through a1: (1.414 + 10) + 1.414. a1 is still cheaper.
  EXPECT_EQ(r.chosen[0], 1);
  EXPECT_NEAR(r.cost_s, (2 * std::sqrt(2.0) + 10.0) / 0.5, 1e-12);
  // A path function that only penalises a1's approach flips the choice.
  const PathLengthFn blocked_a1 = [](const Vec3& a, const Vec3& b) {
    return (b - a).norm() + (b.isApprox(Vec3(1, -1, 1)) ? 10.0 : 0.0);
  };
  EXPECT_EQ(refineLocalTour(startAt(0, 0), tour, {}, blocked_a1).chosen[0], 0);
}

/// Exhaustive reference: every combination of candidates (last layer fixed to its first).
double bruteForce(const RefinementStart& s, const std::vector<RefinementCluster>& tour,
                  const RefinementResult& r, const LocalRefinementConfig& c,
                  std::vector<int>& best_choice) {
  const int k = r.window;
  std::vector<int> idx(static_cast<std::size_t>(k), 0);
  double best = std::numeric_limits<double>::infinity();
  while (true) {
    double cost = 0.0;
    Vec3 p = s.position_W;
    double yaw = s.yaw_rad;
    std::vector<int> choice;
    for (int l = 0; l < k; ++l) {
      const auto ll = static_cast<std::size_t>(l);
      const int v = r.candidates[ll][static_cast<std::size_t>(idx[ll])];
      const RefinementViewpoint& q = tour[ll].viewpoints[static_cast<std::size_t>(v)];
      cost += std::max((q.position_W - p).norm() / c.limits.max_speed_m_s,
                       angleDistance(yaw, q.yaw_rad) / c.limits.max_yaw_rate_rad_s);
      p = q.position_W;
      yaw = q.yaw_rad;
      choice.push_back(v);
    }
    if (cost < best - 1e-12) {
      best = cost;
      best_choice = choice;
    }
    int l = k - 1;
    while (l >= 0 && ++idx[static_cast<std::size_t>(l)] ==
                         static_cast<int>(r.candidates[static_cast<std::size_t>(l)].size())) {
      idx[static_cast<std::size_t>(l)] = 0;
      --l;
    }
    if (l < 0) break;
  }
  return best;
}

TEST(LocalRefinement, MatchesExhaustiveSearchOnRandomTours) {
  Random rng(20261216);
  LocalRefinementConfig c;
  c.max_viewpoints = 4;
  c.max_decay = 0.3;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = static_cast<int>(rng.uniformInt(2, 6));
    std::vector<RefinementCluster> tour(static_cast<std::size_t>(n));
    for (auto& cluster : tour) {
      const int m = static_cast<int>(rng.uniformInt(1, 6));
      for (int v = 0; v < m; ++v) {
        cluster.viewpoints.push_back(vp(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(1, 20),
                                        rng.uniform(-kPi, kPi), rng.uniform(0.5, 1.5)));
      }
    }
    const RefinementStart s = startAt(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-3, 3));
    const RefinementResult r = refineLocalTour(s, tour, c);
    std::vector<int> expected;
    const double best = bruteForce(s, tour, r, c, expected);
    EXPECT_NEAR(r.cost_s, best, 1e-9) << "trial " << trial;
    EXPECT_EQ(r.chosen, expected) << "trial " << trial;
    EXPECT_EQ(static_cast<int>(r.chosen.size()), r.window);
  }
}

TEST(LocalRefinement, IsDeterministic) {
  std::vector<RefinementCluster> tour(3);
  tour[0].viewpoints = {vp(1, 0, 5), vp(0, 1, 5), vp(-1, 0, 5)};
  tour[1].viewpoints = {vp(2, 0, 5), vp(0, 2, 5)};
  tour[2].viewpoints = {vp(3, 3, 5)};
  const RefinementResult a = refineLocalTour(startAt(0, 0), tour);
  const RefinementResult b = refineLocalTour(startAt(0, 0), tour);
  EXPECT_EQ(a.chosen, b.chosen);
  EXPECT_EQ(a.cost_s, b.cost_s);
}

TEST(LocalRefinement, RejectsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<RefinementCluster> ok(2);
  ok[0].viewpoints = {vp(1, 0, 1)};
  ok[1].viewpoints = {vp(2, 0, 1)};
  expectErrorContaining([&] { refineLocalTour(startAt(0, 0), {}); }, "no cluster");
  {
    auto t = ok;
    t[1].viewpoints.clear();
    expectErrorContaining([&] { refineLocalTour(startAt(0, 0), t); }, "cluster 1 has no viewpoint");
  }
  {
    auto t = ok;
    t[1].viewpoints[0].position_W.x() = nan;
    expectErrorContaining([&] { refineLocalTour(startAt(0, 0), t); }, "cluster 1 viewpoint 0");
  }
  {
    auto t = ok;
    t[0].viewpoints[0].yaw_rad = inf;
    expectErrorContaining([&] { refineLocalTour(startAt(0, 0), t); }, "cluster 0 viewpoint 0");
  }
  {
    auto t = ok;
    t[0].viewpoints[0].gain = -1.0;
    expectErrorContaining([&] { refineLocalTour(startAt(0, 0), t); }, "gain -1");
  }
  {
    auto t = ok;
    t[0].viewpoints[0].gain = nan;
    expectErrorContaining([&] { refineLocalTour(startAt(0, 0), t); }, "cluster 0 viewpoint 0");
  }
  RefinementStart s = startAt(0, 0);
  s.velocity_W.y() = inf;
  expectErrorContaining([&] { refineLocalTour(s, ok); }, "non-finite start");
  s = startAt(nan, 0);
  expectErrorContaining([&] { refineLocalTour(s, ok); }, "non-finite start");
  const PathLengthFn broken = [](const Vec3&, const Vec3&) { return -1.0; };
  expectErrorContaining([&] { refineLocalTour(startAt(0, 0), ok, {}, broken); },
                        "path-length function");
  LocalRefinementConfig c;
  c.max_decay = -0.5;
  expectErrorContaining([&] { refineLocalTour(startAt(0, 0), ok, c); },
                        "LocalRefinementConfig.max_decay");
}

}  // namespace
}  // namespace stem::route
