// The search loop's replanning triggers and outcomes (FUEL's FSM, fuel_spec.md 5.7) on a scripted
// closed loop: an exact ray-traced room (tests/map/analytic_scene.h) rendered at the pose the
// planner's own trajectory gives, every 0.1 s, the vehicle following the trajectory exactly.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "map/analytic_scene.h"
#include "planner_test_util.h"
#include "stem/core/error.h"
#include "stem/planner/planner_config.h"
#include "stem/planner/search_planner.h"

namespace stem::planner {
namespace {

using test::smallCamera;

constexpr double kFramePeriodS = 0.1;

/// Drives a SearchPlanner through `world`: each step renders the frame at the trajectory's pose.
class ScriptedLoop {
 public:
  ScriptedLoop(const AlignedBox& room, const Vec3& start, const PlannerConfig& config)
      : planner_(std::make_unique<SearchPlanner>(config, room, room, smallCamera(), test::mount(),
                                                 semantics::PriorityTable::earthquake(), 3)),
        position_(start) {
    world_.room = room;
  }
  /// One frame at t = step * kFramePeriodS.
  void step() {
    const double t = static_cast<double>(steps_++) * kFramePeriodS;
    if (!planner_->trajectory().empty()) {
      const TrajectorySample s = planner_->trajectory().at(t);
      position_ = s.position_W;
      yaw_ = s.yaw_rad;
      velocity_ = s.velocity_W;
    }
    const Transform T_W_C = stem::test::levelCamera(position_, yaw_);
    DepthImage depth = world_.render(smallCamera(), T_W_C);
    LabelImage labels(smallCamera().width, smallCamera().height, 0);
    SensorFrame frame;
    frame.t_s = t;
    frame.depth = &depth;
    frame.labels = &labels;
    frame.T_W_C = T_W_C;
    frame.body = Pose{position_, yaw_};
    frame.velocity_W = velocity_;
    const FrameResult r = planner_->processFrame(frame);
    ASSERT_EQ(r.status, FrameStatus::kIntegrated) << r.message;
  }
  void run(double seconds) {
    const int n = static_cast<int>(seconds / kFramePeriodS + 0.5);
    for (int i = 0; i < n; ++i) step();
  }
  double now() const { return static_cast<double>(steps_) * kFramePeriodS; }
  stem::test::AnalyticScene& world() { return world_; }
  const SearchPlanner& planner() const { return *planner_; }
  const Vec3& position() const { return position_; }

 private:
  std::unique_ptr<SearchPlanner> planner_;
  stem::test::AnalyticScene world_;
  Vec3 position_;
  double yaw_ = 0.0;
  Vec3 velocity_ = Vec3::Zero();
  int steps_ = 0;
};

PlannerConfig testConfig(const std::string& method = "fuel-complete") {
  PlannerConfig config = loadMethod(method);
  config.map.pixel_skip = 1;
  config.map.border_margin_px = 0;
  return config;
}

const AlignedBox kHall{Vec3(-2, -3, 0), Vec3(8, 3, 1.8)};

TEST(ReplanTriggers, StartThenPeriodicAtItsTime) {
  PlannerConfig config = testConfig();
  config.loop.goal_change_min_age_s = 1000.0;  // no goal-cluster replans in between
  ScriptedLoop loop(kHall, Vec3(0, 0, 0.9), config);
  loop.run(20.0);
  const auto& records = loop.planner().planningRecords();
  ASSERT_GE(records.size(), 5u);
  EXPECT_EQ(records.front().trigger, ReplanTrigger::kStart);
  EXPECT_EQ(records.front().t_s, 0.0);
  // A plan's trajectory starts start_horizon_s after the plan; it is replaced periodically at the
  // first frame at which it is older than replan_period_s.
  const double period = config.loop.replan_period_s + config.loop.start_horizon_s;
  int periodic = 0;
  for (std::size_t i = 1; i < records.size(); ++i) {
    EXPECT_NE(records[i].trigger, ReplanTrigger::kStart) << "record " << i;
    if (records[i].trigger != ReplanTrigger::kPeriodic) continue;
    ++periodic;
    // The first plan starts from the vehicle itself, without the horizon.
    const double expected =
        records[i - 1].trigger == ReplanTrigger::kStart ? config.loop.replan_period_s : period;
    const double since = records[i].t_s - records[i - 1].t_s;
    EXPECT_GT(since, expected - 1e-9) << "record " << i;
    EXPECT_LE(since, expected + kFramePeriodS + 1e-9) << "record " << i;
  }
  EXPECT_GT(periodic, 5);
  EXPECT_GT((loop.position() - Vec3(0, 0, 0.9)).norm(), 1.0) << "the vehicle explores";
}

TEST(ReplanTriggers, RemainingFiresOnlyNearTheTrajectorysEnd) {
  PlannerConfig config = testConfig();
  config.loop.replan_period_s = 1000.0;        // no periodic and no goal-cluster replans:
  config.loop.goal_change_min_age_s = 1000.0;  // trajectories run out
  ScriptedLoop loop(kHall, Vec3(0, 0, 0.9), config);
  int remaining = 0;
  for (int i = 0; i < 300; ++i) {
    const double t = loop.now();
    const double end =
        loop.planner().trajectory().empty() ? 0.0 : loop.planner().trajectory().endTime();
    const std::size_t before = loop.planner().planningRecords().size();
    loop.step();
    const auto& records = loop.planner().planningRecords();
    if (records.size() == before) {
      // Not late either: no frame may pass with less than replan_remaining_s left.
      if (i > 0 && loop.planner().status() == SearchStatus::kSearching) {
        EXPECT_GE(end - t, config.loop.replan_remaining_s) << "no replan at t = " << t;
      }
      continue;
    }
    if (i == 0) continue;
    EXPECT_NE(records.back().trigger, ReplanTrigger::kPeriodic);
    EXPECT_NE(records.back().trigger, ReplanTrigger::kGoal);
    if (records.back().trigger == ReplanTrigger::kRemaining) {
      ++remaining;
      EXPECT_LT(end - t, config.loop.replan_remaining_s) << "at t = " << t;
    }
  }
  EXPECT_GT(remaining, 3);
}

TEST(ReplanTriggers, AnObstacleAppearingOnTheTrajectoryTriggersAReplanBeforeItIsReached) {
  PlannerConfig config = testConfig();
  config.loop.goal_change_min_age_s = 1000.0;  // so that only the collision check can fire
  config.loop.replan_period_s = 1000.0;
  ScriptedLoop loop(kHall, Vec3(0, 0, 0.9), config);
  loop.run(2.0);
  // A box appears on the current trajectory, 0.8 m or more ahead of the next frame's pose and
  // within 25 degrees of its camera axis (so that frame sees it): the first frame with such a
  // point.
  const auto pointAheadInView = [&]() -> std::optional<Vec3> {
    const motion::Trajectory& current = loop.planner().trajectory();
    const TrajectorySample next_pose = current.at(loop.now());
    for (double s = loop.now(); s < current.endTime(); s += 0.05) {
      const Vec3 d = current.at(s).position_W - next_pose.position_W;
      const double bearing = std::atan2(d.y(), d.x()) - next_pose.yaw_rad;
      if (d.norm() >= 0.8 && std::abs(std::remainder(bearing, 2 * kPi)) < 25.0 * kPi / 180.0) {
        return current.at(s).position_W;
      }
    }
    return std::nullopt;
  };
  std::optional<Vec3> ahead = pointAheadInView();
  for (int i = 0; i < 300 && !ahead; ++i) {
    loop.step();
    ahead = pointAheadInView();
  }
  ASSERT_TRUE(ahead) << "no trajectory point ahead in view";
  loop.world().solids.push_back(
      AlignedBox{*ahead - Vec3(0.25, 0.25, 0.25), *ahead + Vec3(0.25, 0.25, 0.25)});
  const std::size_t before = loop.planner().planningRecords().size();
  // Space already mapped free needs a few frames of hits to turn occupied (log-odds from p_min):
  // the replan comes within a second, before the vehicle reaches the box.
  for (int i = 0; i < 10 && loop.planner().planningRecords().size() == before; ++i) loop.step();
  const auto& records = loop.planner().planningRecords();
  ASSERT_GT(records.size(), before) << "no replan after an obstacle appeared on the trajectory";
  EXPECT_GT((loop.position() - *ahead).norm(), 0.25 + 0.2) << "the vehicle reached the box";
  EXPECT_EQ(records.back().trigger, ReplanTrigger::kCollision);
  // The new trajectory is clear of the obstacle's inflation.
  const motion::Trajectory& next = loop.planner().trajectory();
  for (double s = loop.now(); s < next.endTime(); s += 0.05) {
    EXPECT_FALSE(loop.planner().occupancy().isInflatedOccupied(next.at(s).position_W)) << s;
  }
}

TEST(ReplanTriggers, ASmallClosedRoomEndsInNoFrontierAndExplorationComplete) {
  const PlannerConfig config = testConfig();
  ScriptedLoop loop(AlignedBox{Vec3(-1.2, -1.2, 0), Vec3(1.2, 1.2, 1.5)}, Vec3(0, 0, 0.75), config);
  for (int i = 0; i < 1200 && loop.planner().status() == SearchStatus::kSearching; ++i) {
    loop.step();
  }
  EXPECT_EQ(loop.planner().status(), SearchStatus::kExplorationComplete);
  // Complete after no_frontier_iterations consecutive iterations without a node: the vehicle
  // turns to observe in all of them but the last, which holds position.
  const auto& records = loop.planner().planningRecords();
  const int n = config.loop.no_frontier_iterations;
  ASSERT_GE(records.size(), static_cast<std::size_t>(n));
  int trailing_without_nodes = 0;
  for (auto it = records.rbegin(); it != records.rend() && it->nodes == 0; ++it) {
    ++trailing_without_nodes;
  }
  EXPECT_EQ(trailing_without_nodes, n);
  for (std::size_t i = records.size() - n; i + 1 < records.size(); ++i) {
    EXPECT_EQ(records[i].outcome, PlanOutcome::kObserve) << "record " << i;
  }
  EXPECT_EQ(records.back().outcome, PlanOutcome::kNoFrontier);
  EXPECT_GT(loop.planner().occupancy().explorationCounts().known,
            0.8 * loop.planner().occupancy().explorationCounts().total);
}

/// The hall of the out-of-reach tests, divided at x = 1.5..1.7 either by a wall with an open side
/// gap (y 2.2..3) or by a grille of 5 cm bars 15 cm apart across the whole hall, which the camera
/// sees through and the inflated vehicle cannot pass.
void addWall(ScriptedLoop& loop, bool grille) {
  if (!grille) {
    loop.world().solids.push_back(AlignedBox{Vec3(1.5, -3, 0), Vec3(1.7, 2.2, 1.8)});
    return;
  }
  for (double y = -2.95; y < 3.0; y += 0.2)
    loop.world().solids.push_back(AlignedBox{Vec3(1.5, y, 0), Vec3(1.7, y + 0.05, 1.8)});
}

TEST(ReplanTriggers, ThePlanBudgetStopsTryingFurtherGoalsOnceSpent) {
  // Executable searches of at most 100 expansions fail for goals behind the grille, so without a
  // plan budget an iteration may try up to 4 goals whose searches expand nodes; with a budget of
  // one expansion no goal is tried after a search that expanded a node.
  const AlignedBox hall{Vec3(-2, -3, 0), Vec3(8, 3, 1.8)};
  const auto records = [&](int plan_budget) {
    PlannerConfig config = testConfig();
    config.path.max_expansions = 100;
    config.path.pocket_check_expansions = 0;
    config.path.plan_max_expansions = plan_budget;
    ScriptedLoop loop(hall, Vec3(0, 0, 0.75), config);
    addWall(loop, true);
    loop.run(40.0);
    return loop.planner().planningRecords();
  };
  int several_unlimited = 0;
  for (const PlanningRecord& r : records(0)) {
    EXPECT_LE(r.goal_attempts, 4);
    EXPECT_LE(r.expanded_goal_attempts, r.goal_attempts);
    if (r.expanded_goal_attempts > 1) ++several_unlimited;
  }
  EXPECT_GT(several_unlimited, 0);  // the budget below has something to stop
  int tried = 0;
  for (const PlanningRecord& r : records(1)) {
    EXPECT_LE(r.expanded_goal_attempts, 1) << r.t_s;
    tried += r.goal_attempts;
  }
  EXPECT_GT(tried, 0);
}

TEST(ReplanTriggers, FrontiersOutOfReachEndTheSearchAfterMaxUnplannedIterations) {
  // Behind the grille the frontiers are seen but out of reach: the searches exhaust the near
  // side (about 3.5 x 6 x 1.8 m). Unreachable goals come back every unreachable_retry_s (1 s here,
  // so never 10 iterations pass without a node) and the search goes on, unless
  // max_unplanned_iterations (over at least the retry time) ends it.
  const AlignedBox hall{Vec3(-2, -3, 0), Vec3(8, 3, 1.8)};
  const auto run = [&](int max_unplanned, SearchStatus& status) {
    PlannerConfig config = testConfig();
    config.path.max_expansions = 1000000;  // each search exhausts the near side
    config.path.plan_max_expansions = 0;
    config.path.pocket_check_expansions = 0;
    config.loop.max_unplanned_iterations = max_unplanned;
    config.loop.unreachable_retry_s = 1.0;  // the marks expire before 10 iterations without nodes
    ScriptedLoop loop(hall, Vec3(0, 0, 0.75), config);
    addWall(loop, true);
    for (int i = 0; i < 1500 && loop.planner().status() == SearchStatus::kSearching; ++i) {
      loop.step();
    }
    status = loop.planner().status();
    return loop.planner().planningRecords();
  };
  SearchStatus unlimited_status{};
  const std::vector<PlanningRecord> unlimited = run(1000000, unlimited_status);
  EXPECT_EQ(unlimited_status, SearchStatus::kSearching);  // 150 s without an end
  SearchStatus status{};
  const std::vector<PlanningRecord> records = run(30, status);
  ASSERT_EQ(status, SearchStatus::kExplorationComplete);
  ASSERT_GE(records.size(), 30u);
  EXPECT_EQ(records.back().outcome, PlanOutcome::kNoFrontier);
  // It ended a streak of at least 30 iterations without a plan, over at least the retry time
  // (1 s), some of them with nodes (all of them unreachable).
  std::size_t first = records.size() - 1;
  while (first > 0 && records[first - 1].outcome != PlanOutcome::kPlanned) --first;
  EXPECT_GE(records.size() - first, 30u);
  EXPECT_GE(records.back().t_s - records[first].t_s, 1.0 - 1e-9);
  int with_nodes = 0;
  for (std::size_t i = first; i + 1 < records.size(); ++i) with_nodes += records[i].nodes > 0;
  EXPECT_GT(with_nodes, 0);
  // A non-positive count is refused with the field's name.
  PlannerConfig bad = testConfig();
  bad.loop.max_unplanned_iterations = 0;
  try {
    bad.validate();
    FAIL() << "accepted max_unplanned_iterations = 0";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("max_unplanned_iterations"), std::string::npos);
  }
}

TEST(ReplanTriggers, AGoalBeyondThePathBudgetNeverEndsTheSearchAsComplete) {
  // Behind the open gap the frontiers are reachable, but from the near side searches of 100
  // expansions (and no coarse fallback) run out of budget before reaching them. Such failures do
  // not count towards max_unplanned_iterations: the search goes on instead of ending "complete"
  // while those frontiers remain (the grille test above ends it: there the searches exhaust the
  // reachable space).
  const AlignedBox hall{Vec3(-2, -3, 0), Vec3(8, 3, 1.8)};
  const auto fly = [&] {
    PlannerConfig config = testConfig();
    config.path.max_expansions = 100;
    config.path.pocket_check_expansions = 0;
    config.path.coarse_fallback_lattice_step = 0;
    config.loop.unreachable_retry_s = 1.0;
    auto loop = std::make_unique<ScriptedLoop>(hall, Vec3(-1.5, -2.5, 0.75), config);
    addWall(*loop, false);
    for (int i = 0; i < 1500 && loop->planner().status() == SearchStatus::kSearching; ++i)
      loop->step();
    return loop;
  };
  const auto trailing_unplanned = [](const std::vector<PlanningRecord>& records) {
    std::size_t first = records.size();
    while (first > 0 && records[first - 1].outcome == PlanOutcome::kUnreachable) --first;
    return first;
  };
  const auto without_fallback = fly();
  EXPECT_EQ(without_fallback->planner().status(), SearchStatus::kSearching);  // 150 s, no end
  const std::vector<PlanningRecord>& records = without_fallback->planner().planningRecords();
  // It ends in far more than 30 iterations without a plan, over far more than the retry time
  // (the old rule's end), every one of them out of budget.
  const std::size_t first = trailing_unplanned(records);
  ASSERT_LT(first, records.size());
  EXPECT_GT(records.size() - first, 30u);
  EXPECT_GT(records.back().t_s - records[first].t_s, 10.0);
  for (std::size_t i = first; i < records.size(); ++i)
    EXPECT_TRUE(records[i].out_of_budget) << records[i].t_s;
}

}  // namespace
}  // namespace stem::planner
