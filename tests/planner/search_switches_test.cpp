// Scenario tests of the search switches of issue 13 on the SearchPlanner itself, with hand-made
// sensor frames (no simulator): each switch changes what the planner does, and is off in
// stem-paper.

#include <gtest/gtest.h>

#include <cmath>

#include "planner_test_util.h"
#include "stem/core/error.h"
#include "stem/planner/planner_config.h"
#include "stem/planner/search_planner.h"

namespace stem::planner {
namespace {

using test::kBox;
using test::kMap;
using test::mount;
using test::smallCamera;

PlannerConfig smallConfig(const char* method) {
  PlannerConfig config = loadMethod(method);
  config.map.pixel_skip = 1;
  config.map.border_margin_px = 0;
  return config;
}

/// A wall of `label` at `depth_m` filling the whole image, seen from (0, 0, 1) looking along +x.
struct WallFrame {
  DepthImage depth;
  LabelImage labels;
  SensorFrame frame;
  WallFrame(const CameraIntrinsics& camera, float depth_m, std::uint16_t label, double t_s)
      : depth(camera.width, camera.height, depth_m), labels(camera.width, camera.height, label) {
    frame.t_s = t_s;
    frame.depth = &depth;
    frame.labels = &labels;
    frame.body = Pose{Vec3(0, 0, 1), 0.0};
    frame.T_W_C = Transform(Eigen::Translation3d(frame.body.position_W)) * mount();
  }
};

TEST(SearchSwitches, SemanticRangeMapsCluesBeyondTheOccupancyRange) {
  const semantics::PriorityTable table = semantics::PriorityTable::earthquake();
  const std::uint16_t blood = table.labels().value("blood").value();
  for (const double range : {0.0, 6.0}) {
    PlannerConfig config = smallConfig("stem-paper");
    config.search.semantic_range_m = range;
    SearchPlanner planner(config, kMap, kBox, smallCamera(), mount(), table, 1);
    // Blood at 5 m: beyond the 3 m occupancy range, within the 6 m semantic range.
    WallFrame wall(smallCamera(), 5.0f, blood, 0.0);
    planner.processFrame(wall.frame);
    EXPECT_EQ(planner.occupancy().state(Vec3(5.05, 0.0, 1.0)), map::VoxelState::kUnknown);
    const float p = planner.priorities().priority(Vec3(5.0 + 0.02, 0.0, 1.0));
    if (range == 0.0) {
      EXPECT_EQ(planner.priorities().numObserved(), 0) << "labels beyond 3 m must be ignored";
    } else {
      EXPECT_GT(planner.priorities().numObserved(), 0);
      EXPECT_NEAR(p, 8.0f, 1e-3) << "the blood voxel at 5 m carries its priority";
    }
  }
}

TEST(SearchSwitches, SemanticRangeRejectsImpossibleValues) {
  PlannerConfig config = smallConfig("stem");
  config.search.semantic_range_m = -1.0;
  EXPECT_THROW(config.validate(), Error);
  config.search.semantic_range_m = std::nan("");
  try {
    config.validate();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("SearchConfig.semantic_range_m"), std::string::npos);
  }
}

TEST(SearchSwitches, ExpectedTimeNeedsTheBeliefAndTheWmlp) {
  EXPECT_TRUE(smallConfig("stem").search.expected_time);
  EXPECT_FALSE(smallConfig("stem-paper").search.expected_time);
  EXPECT_NO_THROW(smallConfig("stem").validate());
  PlannerConfig config = smallConfig("stem");
  config.gain.weighting = gain::GainWeighting::kDiffusion;
  try {
    config.validate();
    ADD_FAILURE() << "expected_time accepted without the belief";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("search.expected_time"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("belief"), std::string::npos) << e.what();
  }
  config = smallConfig("stem");
  config.route.objective = route::Objective::kTspOpen;
  EXPECT_THROW(config.validate(), Error);
}

// A free corridor with a small frontier patch whose only viewpoints see fewer than I_min cells:
// stem-paper (I_min 10) has no node and counts towards "exploration complete"; with the
// search-aware fallback the planner still plans to the patch while the target is missing.
TEST(SearchSwitches, FallbackPlansToFrontiersBelowIMinWhileTheTargetIsMissing) {
  for (const bool fallback : {false, true}) {
    PlannerConfig config = smallConfig("stem-paper");
    config.gain.evaluator.min_gain = 1e6;  // no viewpoint can pass: every patch is "too small"
    config.search.fallback_to_any_gain = fallback;
    SearchPlanner planner(config, kMap, kBox, smallCamera(), mount(),
                          semantics::PriorityTable::earthquake(), 1);
    // Open space ahead (no return: free up to 3 m) with nothing labelled.
    WallFrame open(smallCamera(), std::numeric_limits<float>::infinity(), 0, 0.0);
    for (int k = 0; k < 3; ++k) {
      open.frame.t_s = 0.1 * k;
      planner.processFrame(open.frame);
    }
    ASSERT_FALSE(planner.planningRecords().empty());
    const PlanningRecord& first = planner.planningRecords().front();
    EXPECT_GT(first.clusters, 0);
    if (fallback) {
      EXPECT_GT(first.nodes, 0);
      EXPECT_EQ(first.outcome, PlanOutcome::kPlanned);
    } else {
      EXPECT_EQ(first.nodes, 0);
      EXPECT_NE(first.outcome, PlanOutcome::kPlanned);
    }
  }
}

// The target fills the first frame: with coverage_after_target the tour is solved as the shortest
// open path from then on (nothing is left to search); without it, as the WMLP. The expected-time
// objective weighs the route's end only while the target is missing.
TEST(SearchSwitches, CoverageAfterTargetSwitchesTheRouteToTheShortestPath) {
  for (const bool coverage : {false, true}) {
    PlannerConfig config = smallConfig("stem");
    config.search.coverage_after_target = coverage;
    const semantics::PriorityTable table = semantics::PriorityTable::earthquake();
    SearchPlanner planner(config, kMap, kBox, smallCamera(), mount(), table, 1);
    WallFrame target(smallCamera(), 2.5f, static_cast<std::uint16_t>(table.targetValue()), 0.0);
    // The target covers the left third of the wall; the rest is unlabelled surface, the
    // background against which the target's pixels are a p_max clue.
    for (int v = 0; v < target.labels.height(); ++v)
      for (int u = target.labels.width() / 3; u < target.labels.width(); ++u)
        target.labels.at(u, v) = 0;
    for (int k = 0; k < 3; ++k) {
      target.frame.t_s = 0.1 * k;
      planner.processFrame(target.frame);
    }
    ASSERT_TRUE(planner.targetFound());
    bool solved = false;
    for (const PlanningRecord& r : planner.planningRecords()) {
      if (r.route_objective.empty()) continue;
      solved = true;
      EXPECT_EQ(r.route_objective, coverage ? "tsp-open" : "wmlp");
      if (coverage) {
        EXPECT_EQ(r.route_end_weight, 0.0);
      }
    }
    EXPECT_TRUE(solved) << "no tour was solved";
    // The target's own pixels are a p_max clue; with coverage after the target they move no
    // belief any more (the gains are coverage counts).
    EXPECT_EQ(planner.gain().clueMass() == 0.0, coverage) << "M = " << planner.gain().clueMass();
  }
}

// route.warm_start: from the second solved tour on, the LNS starts from the previous tour's
// viewpoints still present; off (the default) every tour starts cold.
TEST(SearchSwitches, WarmStartCarriesThePreviousTourOver) {
  for (bool warm : {false, true}) {
    PlannerConfig config = smallConfig("stem");
    config.route.warm_start = warm;
    SearchPlanner planner(config, kMap, kBox, smallCamera(), mount(),
                          semantics::PriorityTable::earthquake(), 1);
    WallFrame open(smallCamera(), std::numeric_limits<float>::infinity(), 0, 0.0);
    for (int k = 0; k < 60; ++k) {
      open.frame.t_s = 0.1 * k;
      planner.processFrame(open.frame);
    }
    int solved = 0, carried = 0;
    for (const PlanningRecord& r : planner.planningRecords()) {
      if (r.route_objective.empty()) continue;
      if (solved++ == 0) {
        EXPECT_EQ(r.route_warm_nodes, 0) << "nothing to carry over yet";
      }
      EXPECT_LE(r.route_warm_nodes, r.nodes);
      if (r.route_warm_nodes > 0) ++carried;
    }
    ASSERT_GE(solved, 2) << "needs two solved tours";
    if (warm) {
      EXPECT_GT(carried, 0) << "no tour was warm started";
    } else {
      EXPECT_EQ(carried, 0);
    }
  }
}

// Without the target the expected-time objective gives the route's end a weight (much of the box
// is unknown), stem-paper's WMLP none.
TEST(SearchSwitches, ExpectedTimeWeighsTheRoutesEndWhileMuchIsUnknown) {
  for (const char* method : {"stem", "stem-paper"}) {
    SearchPlanner planner(smallConfig(method), kMap, kBox, smallCamera(), mount(),
                          semantics::PriorityTable::earthquake(), 1);
    WallFrame open(smallCamera(), std::numeric_limits<float>::infinity(), 0, 0.0);
    for (int k = 0; k < 3; ++k) {
      open.frame.t_s = 0.1 * k;
      planner.processFrame(open.frame);
    }
    bool solved = false;
    for (const PlanningRecord& r : planner.planningRecords()) {
      if (r.route_objective.empty()) continue;
      solved = true;
      EXPECT_EQ(r.route_objective, "wmlp") << method;
      if (std::string(method) == "stem") {
        EXPECT_GT(r.route_end_weight, 0.5) << "most of the box is unknown";
        EXPECT_LE(r.route_end_weight, 1.0);
      } else {
        EXPECT_EQ(r.route_end_weight, 0.0);
      }
    }
    EXPECT_TRUE(solved) << method;
  }
}

// A few target pixels 2.5 m ahead (far below the 1 % detection threshold) in open space: with
// target sightings the tour starts at a viewpoint that looks at them from 1 m, without them at a
// frontier viewpoint.
TEST(SearchSwitches, TargetSightingLeadsTheTourToALookFromCloseBy) {
  for (const bool sightings : {false, true}) {
    PlannerConfig config = smallConfig("stem");
    config.search.target_sightings = sightings;
    const semantics::PriorityTable table = semantics::PriorityTable::earthquake();
    SearchPlanner planner(config, kMap, kBox, smallCamera(), mount(), table, 1);
    WallFrame open(smallCamera(), std::numeric_limits<float>::infinity(), 0, 0.0);
    const int u0 = open.labels.width() / 2, v0 = open.labels.height() / 2;
    for (int v = v0; v < v0 + 2; ++v) {
      for (int u = u0; u < u0 + 2; ++u) {
        open.depth.at(u, v) = 2.5f;
        open.labels.at(u, v) = static_cast<std::uint16_t>(table.targetValue());
      }
    }
    planner.processFrame(open.frame);
    ASSERT_FALSE(planner.targetFound()) << "4 pixels are no detection";
    ASSERT_FALSE(planner.tour().empty());
    const gain::PlannerNode& first = planner.tour().front();
    if (sightings) {
      ASSERT_NE(planner.targetSightings(), nullptr);
      ASSERT_EQ(planner.targetSightings()->sightings().size(), 1u);
      const Vec3 s = planner.targetSightings()->sightings()[0].position_W;
      EXPECT_NEAR(s.x(), 2.5, 0.05) << "the camera sits at the body origin";
      EXPECT_EQ(first.cluster, frontier::kNoCluster) << "the sighting's viewpoint comes first";
      EXPECT_NEAR((first.position_W - s).head<2>().norm(), 1.0, 1e-9);
    } else {
      EXPECT_EQ(planner.targetSightings(), nullptr);
      EXPECT_NE(first.cluster, frontier::kNoCluster) << "a frontier viewpoint comes first";
    }
  }
}

}  // namespace
}  // namespace stem::planner
