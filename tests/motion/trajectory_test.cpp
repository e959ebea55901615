#include "stem/motion/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>

#include "stem/core/error.h"
#include "stem/core/random.h"

namespace stem::motion {
namespace {

const SegmentFreeFn kAlwaysFree = [](const Vec3&, const Vec3&) { return true; };

void expectWithinLimits(const Trajectory& trajectory, const MotionLimits& limits) {
  const TrajectoryExtremes extremes = measureExtremes(trajectory);
  EXPECT_LE(extremes.max_speed_m_s, limits.max_speed_m_s + 1e-9);
  EXPECT_LE(extremes.max_acceleration_m_s2, limits.max_acceleration_m_s2 + 1e-6);
  EXPECT_LE(extremes.max_yaw_rate_rad_s, limits.max_yaw_rate_rad_s + 1e-9);
  // What a vehicle tracking the interpolated reference at 100 Hz measures: velocity and
  // acceleration as finite differences of position.
  const double dt = 0.01;
  Vec3 previous_position = trajectory.at(trajectory.startTime()).position_W;
  Vec3 previous_velocity = trajectory.samples().front().velocity_W;
  double worst_acceleration = 0.0;
  for (double t = trajectory.startTime() + dt; t <= trajectory.endTime() + dt; t += dt) {
    const Vec3 position = trajectory.at(t).position_W;
    const Vec3 velocity = (position - previous_position) / dt;
    worst_acceleration = std::max(worst_acceleration, (velocity - previous_velocity).norm() / dt);
    ASSERT_LE(velocity.norm(), limits.max_speed_m_s * 1.01);
    previous_position = position;
    previous_velocity = velocity;
  }
  EXPECT_LE(worst_acceleration, limits.max_acceleration_m_s2 * 1.02);
}

TEST(Trajectory, StraightLineEndsAtRestAtGoalWithGoalYaw) {
  TrajectoryConfig config;
  const MotionStart start{10.0, Vec3(0, 0, 1), Vec3::Zero(), 0.0};
  const Trajectory trajectory = planTrajectory(start, {Vec3(3, 0, 1)}, 1.0, config, kAlwaysFree);
  ASSERT_FALSE(trajectory.empty());
  EXPECT_DOUBLE_EQ(trajectory.startTime(), 10.0);
  const TrajectorySample end = trajectory.samples().back();
  EXPECT_NEAR((end.position_W - Vec3(3, 0, 1)).norm(), 0.0, 1e-9);
  EXPECT_EQ(end.velocity_W.norm(), 0.0);
  EXPECT_NEAR(wrapAngle(end.yaw_rad - 1.0), 0.0, 1e-9);
  // Trapezoid: 3 m at v = 0.5 m/s with tangential acceleration a_t takes 3 / v + v / a_t.
  const double a_t = config.acceleration_share * config.limits.max_acceleration_m_s2;
  EXPECT_NEAR(trajectory.duration(), 3.0 / 0.5 + 0.5 / a_t, 0.1);
  EXPECT_NEAR(trajectory.length(), 3.0, 1e-6);
  expectWithinLimits(trajectory, config.limits);
}

TEST(Trajectory, RotationInPlaceTakesYawOverOmega) {
  TrajectoryConfig config;
  const MotionStart start{0.0, Vec3(1, 1, 1), Vec3::Zero(), 0.0};
  const Trajectory trajectory = planTrajectory(start, {}, kPi / 2, config, kAlwaysFree);
  EXPECT_NEAR(trajectory.duration(), (kPi / 2) / 0.7, config.sample_period_s + 1e-9);
  EXPECT_LT(trajectory.length(), 1e-12);
  expectWithinLimits(trajectory, config.limits);
  // The turn goes the short way across +-pi.
  const Trajectory wrap = planTrajectory(MotionStart{0.0, Vec3(1, 1, 1), Vec3::Zero(), 3.0}, {},
                                         -3.0, config, kAlwaysFree);
  EXPECT_LT(wrap.duration(), 0.5);
}

TEST(Trajectory, RandomPolylinesRespectLimitsAndContinuity) {
  TrajectoryConfig config;
  Random random(3);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vec3> waypoints;
    Vec3 p(0, 0, 1);
    const int n = static_cast<int>(random.uniformInt(1, 6));
    for (int i = 0; i < n; ++i) {
      p += Vec3(random.uniform(-2, 2), random.uniform(-2, 2), random.uniform(-0.3, 0.3));
      waypoints.push_back(p);
    }
    const Vec3 v0 = trial % 2 ? Vec3(random.uniform(-0.35, 0.35), random.uniform(-0.35, 0.35), 0)
                              : Vec3::Zero();
    const MotionStart start{0.0, Vec3(0, 0, 1), v0, random.uniform(-kPi, kPi)};
    const Trajectory trajectory =
        planTrajectory(start, waypoints, random.uniform(-kPi, kPi), config, kAlwaysFree);
    expectWithinLimits(trajectory, config.limits);
    // Continuous velocity: the first sample carries the start velocity.
    EXPECT_NEAR((trajectory.samples().front().velocity_W - v0).norm(), 0.0, 1e-12);
    EXPECT_NEAR((trajectory.samples().back().position_W - waypoints.back()).norm(), 0.0, 1e-9);
    // Interpolated states between samples stay near the samples' speed limit.
    for (double t = 0; t < trajectory.endTime(); t += 0.013) {
      ASSERT_LE(trajectory.at(t).velocity_W.norm(), config.limits.max_speed_m_s * 1.05);
    }
  }
}

TEST(Trajectory, BlockedBlendStopsAtCorner) {
  TrajectoryConfig config;
  // Only segments along the axes are free: any blend cutting the corner is rejected.
  const SegmentFreeFn axis_only = [](const Vec3& a, const Vec3& b) {
    const Vec3 d = (b - a).cwiseAbs();
    return d.x() < 1e-9 || d.y() < 1e-9;
  };
  const MotionStart start{0.0, Vec3(0, 0, 1), Vec3::Zero(), 0.0};
  const Trajectory trajectory =
      planTrajectory(start, {Vec3(2, 0, 1), Vec3(2, 2, 1)}, 0.0, config, axis_only);
  bool passed_corner_at_rest = false;
  for (const auto& s : trajectory.samples()) {
    const Vec3 d = s.position_W - Vec3(2, 0, 1);
    // Every sample lies on one of the two free legs.
    EXPECT_TRUE(std::abs(s.position_W.y()) < 1e-9 || std::abs(s.position_W.x() - 2) < 1e-9)
        << s.position_W.transpose();
    if (d.norm() < 0.02) passed_corner_at_rest |= s.velocity_W.norm() < 0.1;
  }
  EXPECT_TRUE(passed_corner_at_rest);
  expectWithinLimits(trajectory, config.limits);
}

TEST(Trajectory, TruncationKeepsPrefix) {
  TrajectoryConfig config;
  const Trajectory trajectory =
      planTrajectory(MotionStart{}, {Vec3(2, 0, 0)}, 0.0, config, kAlwaysFree);
  const Trajectory cut = trajectory.truncatedAt(1.0);
  EXPECT_NEAR(cut.endTime(), 1.0, 1e-12);
  EXPECT_TRUE(cut.samples().back().position_W.isApprox(trajectory.at(1.0).position_W));
}

TEST(Trajectory, BadInputIsRejected) {
  TrajectoryConfig config;
  config.limits.max_speed_m_s = 0.0;
  EXPECT_THROW(planTrajectory(MotionStart{}, {Vec3(1, 0, 0)}, 0.0, config, kAlwaysFree), Error);
  config = TrajectoryConfig{};
  EXPECT_THROW(planTrajectory(MotionStart{}, {Vec3(std::nan(""), 0, 0)}, 0.0, config, kAlwaysFree),
               Error);
  EXPECT_THROW(planTrajectory(MotionStart{}, {Vec3(1, 0, 0)}, INFINITY, config, kAlwaysFree),
               Error);
}

}  // namespace
}  // namespace stem::motion
