#include "stem/motion/fly_through.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

#include "stem/core/error.h"
#include "stem/core/random.h"
#include "stem/sim/vehicle.h"

namespace stem::motion {
namespace {

const SegmentFreeFn kAlwaysFree = [](const Vec3&, const Vec3&) { return true; };

TrajectoryConfig flyConfig() {
  TrajectoryConfig config;
  config.fly_through = true;
  return config;
}

/// Flies `trajectory` with the simulator's vehicle (10 ms steps, finite differences, no
/// tolerance) from `t_begin_s` (where the vehicle is at rest on it) to its end plus `extra_s`;
/// returns the violations.
std::vector<sim::LimitViolation> flyWithVehicle(const Trajectory& trajectory, double t_begin_s,
                                                const MotionLimits& limits, double extra_s = 0.5) {
  sim::VehicleConfig vehicle;
  vehicle.limits = limits;
  vehicle.limit_tolerance = 1e-6;
  const TrajectorySample first = trajectory.at(t_begin_s);
  sim::Vehicle mav(vehicle, Pose{first.position_W, first.yaw_rad}, t_begin_s);
  auto shared = std::make_shared<const Trajectory>(trajectory);
  mav.setTrajectory(sim::Trajectory([shared](double t) { return shared->at(t); },
                                    trajectory.startTime(), trajectory.endTime()));
  const int steps =
      static_cast<int>(std::ceil((trajectory.endTime() + extra_s - t_begin_s) / 0.01));
  for (int i = 0; i < steps; ++i) mav.step(0.01);
  return mav.violations();
}

void expectWithinLimits(const Trajectory& trajectory, const MotionLimits& limits) {
  const TrajectoryExtremes extremes = measureExtremes(trajectory);
  EXPECT_LE(extremes.max_speed_m_s, limits.max_speed_m_s + 1e-9);
  EXPECT_LE(extremes.max_acceleration_m_s2, limits.max_acceleration_m_s2 + 1e-9);
  EXPECT_LE(extremes.max_yaw_rate_rad_s, limits.max_yaw_rate_rad_s + 1e-9);
  // Hermite acceleration of the reference, densely.
  for (double t = trajectory.startTime(); t < trajectory.endTime(); t += 0.0037) {
    ASSERT_LE(trajectory.accelerationAt(t).norm(), limits.max_acceleration_m_s2 + 1e-9) << t;
  }
}

/// The spliced reference the planner sends (SearchPlanner::adoptTrajectory): the current
/// trajectory before t0, then the new one.
Trajectory splice(const Trajectory& current, const Trajectory& next, double t0) {
  std::vector<TrajectorySample> samples;
  const Trajectory kept = current.truncatedAt(t0);
  for (const auto& s : kept.samples()) {
    if (s.t_s < t0) samples.push_back(s);
  }
  for (const auto& s : next.samples()) {
    if (samples.empty() || s.t_s > samples.back().t_s) samples.push_back(s);
  }
  return Trajectory(std::move(samples));
}

MotionStart startAt(const Trajectory& trajectory, double t0) {
  const TrajectorySample s = trajectory.at(t0);
  MotionStart start{t0, s.position_W, s.velocity_W, s.yaw_rad};
  start.acceleration_W = trajectory.accelerationAt(t0);
  return start;
}

/// Index of the sample nearest to `p`.
std::size_t nearestSample(const Trajectory& trajectory, const Vec3& p) {
  const auto& s = trajectory.samples();
  std::size_t best = 0;
  for (std::size_t i = 1; i < s.size(); ++i) {
    if ((s[i].position_W - p).norm() < (s[best].position_W - p).norm()) best = i;
  }
  return best;
}

/// A course of three viewpoints with moderate corners (45 to 90 degrees).
std::vector<MotionLeg> threeViewpointCourse() {
  return {MotionLeg{{Vec3(2, 0, 1), Vec3(3, 1, 1)}, 1.2}, MotionLeg{{Vec3(3, 3, 1)}, 2.0},
          MotionLeg{{Vec3(1, 3, 1.5), Vec3(0, 2, 1.5)}, -2.0}};
}

TEST(FlyThrough, PassesViewpointsAtSpeedWithTheirYawAndEndsAtRest) {
  const TrajectoryConfig config = flyConfig();
  const MotionStart start{5.0, Vec3(0, 0, 1), Vec3::Zero(), 0.0};
  const std::vector<MotionLeg> legs = threeViewpointCourse();
  const Trajectory trajectory = planFlyThrough(start, legs, config, kAlwaysFree);
  ASSERT_FALSE(trajectory.empty());
  expectWithinLimits(trajectory, config.limits);
  EXPECT_TRUE(flyWithVehicle(trajectory, trajectory.startTime(), config.limits).empty());
  // Viewpoints 1 and 2 are passed within the pass tolerance, at speed, with their yaw.
  std::vector<double> pass_times;
  for (std::size_t i = 0; i + 1 < legs.size(); ++i) {
    const std::size_t k = nearestSample(trajectory, legs[i].path_W.back());
    const TrajectorySample& s = trajectory.samples()[k];
    // (+ 1 mm: sample positions integrate the velocities and drift a fraction of a millimetre)
    EXPECT_LE((s.position_W - legs[i].path_W.back()).norm(), config.pass_tolerance_m + 1e-3);
    EXPECT_NEAR(wrapAngle(s.yaw_rad - legs[i].yaw_rad), 0.0, 1e-9) << "viewpoint " << i;
    EXPECT_GT(s.velocity_W.norm(), 0.15) << "viewpoint " << i;
    pass_times.push_back(s.t_s);
  }
  // Never slower than a floor between the first and the last viewpoint passed.
  for (double t = pass_times.front(); t <= pass_times.back(); t += 0.01) {
    ASSERT_GT(trajectory.at(t).velocity_W.norm(), 0.15) << t;
  }
  const TrajectorySample end = trajectory.samples().back();
  EXPECT_NEAR((end.position_W - Vec3(0, 2, 1.5)).norm(), 0.0, 1e-9);
  EXPECT_EQ(end.velocity_W.norm(), 0.0);
  EXPECT_NEAR(wrapAngle(end.yaw_rad + 2.0), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(trajectory.startTime(), 5.0);
}

TEST(FlyThrough, LargeYawTurnSlowsOnlyItsLeg) {
  TrajectoryConfig config = flyConfig();
  const MotionStart start{0.0, Vec3(0, 0, 1), Vec3::Zero(), 0.0};
  // A straight line; viewpoint 1 (at x = 2) wants yaw pi, i.e. a half turn within ~1.5 m.
  const std::vector<MotionLeg> legs{MotionLeg{{Vec3(2, 0, 1)}, kPi - 0.01},
                                    MotionLeg{{Vec3(6, 0, 1)}, kPi - 0.01}};
  const Trajectory trajectory = planFlyThrough(start, legs, config, kAlwaysFree);
  ASSERT_FALSE(trajectory.empty());
  expectWithinLimits(trajectory, config.limits);
  const std::size_t k = nearestSample(trajectory, Vec3(2, 0, 1));
  const TrajectorySample& pass = trajectory.samples()[k];
  EXPECT_NEAR(wrapAngle(pass.yaw_rad - (kPi - 0.01)), 0.0, 1e-9);
  // The turn of ~pi at 0.7 rad/s needs ~4.5 s for the first 2 m; the vehicle slows down for it
  // but does not stop, and the second leg (no turn) is flown at full speed.
  EXPECT_GE(pass.t_s, (kPi - 0.01) / config.limits.max_yaw_rate_rad_s - 1e-6);
  EXPECT_GT(pass.velocity_W.norm(), 0.05);
  double top = 0.0;
  for (const auto& s : trajectory.samples()) {
    if (s.position_W.x() > 3 && s.position_W.x() < 5) top = std::max(top, s.velocity_W.norm());
  }
  EXPECT_GT(top, 0.49);
}

TEST(FlyThrough, RandomCoursesStayWithinLimits) {
  const TrajectoryConfig config = flyConfig();
  Random random(11);
  int planned = 0;
  for (int trial = 0; trial < 150; ++trial) {
    std::vector<MotionLeg> legs;
    Vec3 p(0, 0, 1);
    const int leg_count = static_cast<int>(random.uniformInt(1, 4));
    for (int i = 0; i < leg_count; ++i) {
      MotionLeg leg;
      const int points = static_cast<int>(random.uniformInt(1, 3));
      for (int j = 0; j < points; ++j) {
        p += Vec3(random.uniform(-2, 2), random.uniform(-2, 2), random.uniform(-0.3, 0.3));
        leg.path_W.push_back(p);
      }
      leg.yaw_rad = random.uniform(-kPi, kPi);
      legs.push_back(leg);
    }
    const MotionStart start{0.0, Vec3(0, 0, 1), Vec3::Zero(), random.uniform(-kPi, kPi)};
    const Trajectory trajectory = planFlyThrough(start, legs, config, kAlwaysFree);
    ASSERT_FALSE(trajectory.empty()) << "trial " << trial;
    ++planned;
    expectWithinLimits(trajectory, config.limits);
    EXPECT_TRUE(flyWithVehicle(trajectory, 0.0, config.limits).empty()) << "trial " << trial;
    EXPECT_NEAR((trajectory.samples().back().position_W - p).norm(), 0.0, 1e-9);
    EXPECT_NEAR(wrapAngle(trajectory.samples().back().yaw_rad - legs.back().yaw_rad), 0.0, 1e-9);
  }
  EXPECT_EQ(planned, 150);
}

TEST(FlyThrough, SplicesFromAMovingStateWithinLimits) {
  // Chains of replans as the search loop makes them: every 0.4 to 2 s a new course is planned
  // from the current trajectory's state a short horizon ahead, and spliced onto it.
  const TrajectoryConfig config = flyConfig();
  int splices = 0, continued = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    Random random(seed);
    auto randomLegs = [&](const Vec3& from) {
      std::vector<MotionLeg> legs;
      Vec3 p = from;
      const int leg_count = static_cast<int>(random.uniformInt(1, 3));
      for (int i = 0; i < leg_count; ++i) {
        MotionLeg leg;
        const int points = static_cast<int>(random.uniformInt(1, 3));
        for (int j = 0; j < points; ++j) {
          p += Vec3(random.uniform(-2, 2), random.uniform(-2, 2), random.uniform(-0.2, 0.2));
          leg.path_W.push_back(p);
        }
        leg.yaw_rad = random.uniform(-kPi, kPi);
        legs.push_back(leg);
      }
      return legs;
    };
    const MotionStart rest{0.0, Vec3(0, 0, 1), Vec3::Zero(), 0.0};
    Trajectory reference = planFlyThrough(rest, randomLegs(rest.position_W), config, kAlwaysFree);
    ASSERT_FALSE(reference.empty());
    double t = 0.0;
    for (int replan = 0; replan < 8; ++replan) {
      t += random.uniform(0.4, 2.0);
      if (t + 0.2 >= reference.endTime()) break;
      const double t0 = t + 0.2;  // the planner's start horizon
      const MotionStart start = startAt(reference, t0);
      const Trajectory next =
          planFlyThrough(start, randomLegs(start.position_W), config, kAlwaysFree);
      ++splices;
      if (next.empty()) continue;  // the caller keeps its trajectory
      ++continued;
      ASSERT_NEAR((next.samples().front().velocity_W - start.velocity_W).norm(), 0.0, 1e-12);
      ASSERT_NEAR((next.samples().front().position_W - start.position_W).norm(), 0.0, 1e-12);
      expectWithinLimits(next, config.limits);
      reference = splice(reference, next, t0);
    }
    expectWithinLimits(reference, config.limits);
    const auto violations = flyWithVehicle(reference, 0.0, config.limits);
    EXPECT_TRUE(violations.empty())
        << "seed " << seed << ": " << toString(violations[0].kind) << " " << violations[0].peak
        << " at " << violations[0].t_begin_s;
  }
  EXPECT_GT(splices, 150);
  // With free space every moving start can be continued.
  EXPECT_EQ(continued, splices);
}

TEST(FlyThrough, ReplanAtSpeedCurvesInsteadOfOvershooting) {
  // Moving along +x at v_max; the new path turns to +y at the current position.
  const TrajectoryConfig fly = flyConfig();
  TrajectoryConfig old = fly;
  old.fly_through = false;
  const MotionStart start{0.0, Vec3(0, 0, 1), Vec3(0.5, 0, 0), 0.0};
  const std::vector<MotionLeg> legs{MotionLeg{{Vec3(0, 0, 1), Vec3(0, 3, 1)}, kPi / 2}};
  const Trajectory a = planMotion(start, legs, old, kAlwaysFree);
  const Trajectory b = planMotion(start, legs, fly, kAlwaysFree);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  double overshoot_old = 0.0, overshoot_new = 0.0, slowest_new = 1.0;
  for (const auto& s : a.samples()) overshoot_old = std::max(overshoot_old, s.position_W.x());
  for (const auto& s : b.samples()) {
    overshoot_new = std::max(overshoot_new, s.position_W.x());
    if (s.position_W.y() < 2.0) slowest_new = std::min(slowest_new, s.velocity_W.norm());
  }
  std::cout << "[ replan ] overshoot old " << overshoot_old << " m, new " << overshoot_new
            << " m; duration old " << a.duration() << " s, new " << b.duration() << " s\n";
  EXPECT_LT(overshoot_new, 0.8 * overshoot_old);
  EXPECT_LT(b.duration(), a.duration() - 1.0);
  EXPECT_GT(slowest_new, 0.2);  // the turn is flown, not stopped at
  expectWithinLimits(b, fly.limits);
  EXPECT_NEAR((b.samples().front().velocity_W - start.velocity_W).norm(), 0.0, 1e-12);
}

TEST(FlyThrough, BlockedEntryCurveFallsBackToStraightBraking) {
  const TrajectoryConfig config = flyConfig();
  // Moving along +x; the path goes up the y axis. The triangle between the axes and the line
  // from (0.45, 0) to (0, 3) is blocked, so every entry curve is; a straight braking prefix
  // along the x axis and a segment back to the path pass to its right.
  const auto in_triangle = [](const Vec3& q) {
    return q.y() > 0.01 && q.x() > 0.01 && q.x() < 0.45 * (1 - q.y() / 3) - 0.01;
  };
  const SegmentFreeFn is_free = [&](const Vec3& a, const Vec3& b) {
    for (int i = 0; i <= 50; ++i) {
      if (in_triangle(a + (b - a) * (i / 50.0))) return false;
    }
    return true;
  };
  const MotionStart start{0.0, Vec3(0, 0, 1), Vec3(0.5, 0, 0), 0.0};
  const std::vector<MotionLeg> legs{MotionLeg{{Vec3(0, 3, 1)}, kPi / 2}};
  const Trajectory trajectory = planFlyThrough(start, legs, config, is_free);
  ASSERT_FALSE(trajectory.empty());
  expectWithinLimits(trajectory, config.limits);
  EXPECT_NEAR((trajectory.samples().front().velocity_W - start.velocity_W).norm(), 0.0, 1e-12);
  double reach = 0.0;
  const auto& s = trajectory.samples();
  for (std::size_t i = 1; i < s.size(); ++i) {
    EXPECT_TRUE(is_free(s[i - 1].position_W, s[i].position_W)) << s[i].position_W.transpose();
    reach = std::max(reach, s[i].position_W.x());
  }
  EXPECT_GT(reach, 0.45);  // it went straight first
  EXPECT_NEAR((s.back().position_W - Vec3(0, 3, 1)).norm(), 0.0, 1e-9);

  // Everything off the x axis blocked: the start velocity cannot be continued into the path.
  const SegmentFreeFn axis = [](const Vec3& a, const Vec3& b) {
    return std::abs(a.y()) < 1e-9 && std::abs(b.y()) < 1e-9;
  };
  EXPECT_TRUE(planFlyThrough(start, legs, config, axis).empty());
}

TEST(FlyThrough, BlockedCornerBlendStopsAtTheCorner) {
  const TrajectoryConfig config = flyConfig();
  const SegmentFreeFn axis_only = [](const Vec3& a, const Vec3& b) {
    const Vec3 d = (b - a).cwiseAbs();
    return d.x() < 1e-9 || d.y() < 1e-9;
  };
  const MotionStart start{0.0, Vec3(0, 0, 1), Vec3::Zero(), 0.0};
  const std::vector<MotionLeg> legs{MotionLeg{{Vec3(2, 0, 1)}, 0.5},
                                    MotionLeg{{Vec3(2, 2, 1)}, 0.0}};
  const Trajectory trajectory = planFlyThrough(start, legs, config, axis_only);
  ASSERT_FALSE(trajectory.empty());
  bool stopped_at_corner = false;
  for (const auto& s : trajectory.samples()) {
    EXPECT_TRUE(std::abs(s.position_W.y()) < 1e-9 || std::abs(s.position_W.x() - 2) < 1e-9)
        << s.position_W.transpose();
    if ((s.position_W - Vec3(2, 0, 1)).norm() < 1e-9) {
      stopped_at_corner |= s.velocity_W.norm() == 0.0;
      EXPECT_NEAR(wrapAngle(s.yaw_rad - 0.5), 0.0, 1e-9);
    }
  }
  EXPECT_TRUE(stopped_at_corner);
  expectWithinLimits(trajectory, config.limits);
}

TEST(FlyThrough, NoMotionBrakesAndTurnsInPlace) {
  const TrajectoryConfig config = flyConfig();
  const MotionStart rest{0.0, Vec3(1, 1, 1), Vec3::Zero(), 0.0};
  const Trajectory turn = planFlyThrough(rest, {MotionLeg{{}, kPi / 2}}, config, kAlwaysFree);
  ASSERT_FALSE(turn.empty());
  EXPECT_NEAR(turn.duration(), (kPi / 2) / 0.7, config.sample_period_s + 0.01);
  EXPECT_LT(turn.length(), 1e-12);
  expectWithinLimits(turn, config.limits);
  const MotionStart moving{0.0, Vec3(1, 1, 1), Vec3(0, 0.4, 0), 0.0};
  const Trajectory brake = planFlyThrough(moving, {MotionLeg{{}, 1.0}}, config, kAlwaysFree);
  ASSERT_FALSE(brake.empty());
  expectWithinLimits(brake, config.limits);
  EXPECT_EQ(brake.samples().back().velocity_W.norm(), 0.0);
  EXPECT_NEAR(wrapAngle(brake.samples().back().yaw_rad - 1.0), 0.0, 1e-9);
  EXPECT_GT(brake.samples().back().position_W.y(), 1.1);
}

TEST(FlyThrough, OffModeIsTodaysPlanner) {
  TrajectoryConfig config;
  config.fly_through = false;
  const MotionStart start{1.0, Vec3(0, 0, 1), Vec3(0.2, 0.1, 0), 0.3};
  const std::vector<MotionLeg> legs = threeViewpointCourse();
  const Trajectory a = planMotion(start, legs, config, kAlwaysFree);
  const Trajectory b = planTrajectory(start, legs[0].path_W, legs[0].yaw_rad, config, kAlwaysFree);
  ASSERT_EQ(a.samples().size(), b.samples().size());
  for (std::size_t i = 0; i < a.samples().size(); ++i) {
    const auto &x = a.samples()[i], &y = b.samples()[i];
    ASSERT_EQ(x.t_s, y.t_s);
    ASSERT_EQ(x.position_W, y.position_W);
    ASSERT_EQ(x.velocity_W, y.velocity_W);
    ASSERT_EQ(x.yaw_rad, y.yaw_rad);
    ASSERT_EQ(x.yaw_rate_rad_s, y.yaw_rate_rad_s);
  }
}

TEST(FlyThrough, BadInputIsRejected) {
  const TrajectoryConfig config = flyConfig();
  const MotionStart start{};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(planFlyThrough(start, {}, config, kAlwaysFree), Error);
  EXPECT_THROW(planFlyThrough(start, {MotionLeg{{Vec3(nan, 0, 0)}, 0.0}}, config, kAlwaysFree),
               Error);
  EXPECT_THROW(planFlyThrough(start, {MotionLeg{{Vec3(1, 0, 0)}, nan}}, config, kAlwaysFree),
               Error);
  MotionStart bad = start;
  bad.velocity_W.x() = nan;
  EXPECT_THROW(planFlyThrough(bad, {MotionLeg{{Vec3(1, 0, 0)}, 0.0}}, config, kAlwaysFree), Error);
  bad = start;
  bad.acceleration_W.y() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(planFlyThrough(bad, {MotionLeg{{Vec3(1, 0, 0)}, 0.0}}, config, kAlwaysFree), Error);
  bad = start;
  bad.yaw_rad = nan;
  EXPECT_THROW(planMotion(bad, {MotionLeg{{Vec3(1, 0, 0)}, 0.0}}, config, kAlwaysFree), Error);
  TrajectoryConfig wrong = config;
  wrong.pass_tolerance_m = 0.0;
  EXPECT_THROW(planFlyThrough(start, {MotionLeg{{Vec3(1, 0, 0)}, 0.0}}, wrong, kAlwaysFree), Error);
  wrong = config;
  wrong.normal_share = 1.0;
  EXPECT_THROW(planFlyThrough(start, {MotionLeg{{Vec3(1, 0, 0)}, 0.0}}, wrong, kAlwaysFree), Error);
}

TEST(FlyThroughMeasurement, ThreeViewpointCourseOldVersusNew) {
  // Today: one trajectory per viewpoint, each from rest to rest (the search loop plans to the
  // first tour node and arrives there at rest). New: one fly-through trajectory.
  TrajectoryConfig old_config;
  const TrajectoryConfig fly = flyConfig();
  const std::vector<MotionLeg> legs = threeViewpointCourse();
  MotionStart start{0.0, Vec3(0, 0, 1), Vec3::Zero(), 0.0};
  double old_time = 0.0, old_length = 0.0;
  for (const MotionLeg& leg : legs) {
    const Trajectory piece =
        planTrajectory(start, leg.path_W, leg.yaw_rad, old_config, kAlwaysFree);
    old_time += piece.duration();
    old_length += piece.length();
    const TrajectorySample end = piece.samples().back();
    start = MotionStart{end.t_s, end.position_W, Vec3::Zero(), end.yaw_rad};
  }
  const Trajectory flown =
      planFlyThrough(MotionStart{0.0, Vec3(0, 0, 1), Vec3::Zero(), 0.0}, legs, fly, kAlwaysFree);
  std::cout << "[ course ] 3 viewpoints: old " << old_time << " s (" << old_length
            << " m), fly-through " << flown.duration() << " s (" << flown.length() << " m)\n";
  RecordProperty("old_s", std::to_string(old_time));
  RecordProperty("fly_through_s", std::to_string(flown.duration()));
  EXPECT_LT(flown.duration(), 0.85 * old_time);
}

}  // namespace
}  // namespace stem::motion
