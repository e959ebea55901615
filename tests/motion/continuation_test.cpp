// Continuing the commanded trajectory (motion/continuation.h): the start a horizon ahead, the
// splice without a velocity jump, the refusal of a plan that cannot take over, and holding.

#include "stem/motion/continuation.h"

#include <gtest/gtest.h>

namespace stem::motion {
namespace {

/// Straight flight along +x at 0.4 m/s from t = 10 s to 15 s, sampled every 0.05 s.
Trajectory cruise() {
  std::vector<TrajectorySample> samples;
  for (int k = 0; k <= 100; ++k) {
    const double t = 10.0 + 0.05 * k;
    samples.push_back({t, Vec3(0.4 * (t - 10.0), 0, 1), Vec3(0.4, 0, 0), 0.0, 0.0});
  }
  return Trajectory(std::move(samples));
}

const SegmentFreeFn kAllFree = [](const Vec3&, const Vec3&) { return true; };
const SegmentFreeFn kNothingFree = [](const Vec3&, const Vec3&) { return false; };

TEST(Continuation, StartIsTheCurrentTrajectoryAHorizonAheadOrTheVehicle) {
  const MotionStart vehicle{3.0, Vec3(1, 2, 1), Vec3(0.1, 0, 0), 0.5};
  const MotionStart from_vehicle = continuationStart(Trajectory{}, 3.0, 0.2, vehicle);
  EXPECT_EQ(from_vehicle.t_s, 3.0);
  EXPECT_EQ(from_vehicle.position_W, vehicle.position_W);

  const MotionStart ahead = continuationStart(cruise(), 12.0, 0.2, vehicle);
  EXPECT_DOUBLE_EQ(ahead.t_s, 12.2);
  EXPECT_NEAR(ahead.position_W.x(), 0.4 * 2.2, 1e-9);
  EXPECT_NEAR(ahead.velocity_W.x(), 0.4, 1e-9);
}

TEST(Continuation, SpliceKeepsThePresentAndThenFollowsTheNewPlan) {
  const Trajectory current = cruise();
  const MotionStart start = continuationStart(current, 12.0, 0.2, {});
  // A plan from the start state that keeps flying at the same velocity.
  const Trajectory next(
      {{start.t_s, start.position_W, start.velocity_W, 0.0, 0.0},
       {start.t_s + 1.0, start.position_W + Vec3(0.4, 0, 0), start.velocity_W, 0.0, 0.0}});
  const std::optional<Trajectory> commanded = continueWith(current, next, start, 0.2);
  ASSERT_TRUE(commanded.has_value());
  // Kept from "now" minus kKeepBeforeNowS (12.0 - 0.1) up to the start, then the plan.
  EXPECT_NEAR(commanded->startTime(), 11.9, 1e-9);
  EXPECT_DOUBLE_EQ(commanded->endTime(), next.endTime());
  EXPECT_NEAR(commanded->at(12.0).position_W.x(), 0.8, 1e-9);
  EXPECT_NEAR(commanded->at(start.t_s + 0.5).position_W.x(), start.position_W.x() + 0.2, 1e-9);
  for (std::size_t i = 1; i < commanded->samples().size(); ++i) {
    EXPECT_GT(commanded->samples()[i].t_s, commanded->samples()[i - 1].t_s);
  }
}

TEST(Continuation, APlanThatDoesNotContinueTheVelocityIsRefused) {
  const Trajectory current = cruise();
  const MotionStart start = continuationStart(current, 12.0, 0.2, {});
  const Trajectory from_rest({{start.t_s, start.position_W, Vec3::Zero(), 0.0, 0.0},
                              {start.t_s + 1.0, start.position_W, Vec3::Zero(), 0.0, 0.0}});
  EXPECT_FALSE(continuesFrom(from_rest, start));
  EXPECT_FALSE(continueWith(current, from_rest, start, 0.2).has_value());
  EXPECT_FALSE(continuesFrom(Trajectory{}, start));
}

TEST(Continuation, HoldBrakesAlongTheVelocityOrHoversAtRest) {
  const Trajectory current = cruise();
  const TrajectoryConfig config;
  const MotionStart moving = continuationStart(current, 12.0, 0.2, {});
  const std::optional<Trajectory> brake = hold(current, moving, 0.2, config, kAllFree);
  ASSERT_TRUE(brake.has_value());
  EXPECT_NEAR(brake->at(moving.t_s).velocity_W.x(), 0.4, 1e-6);
  const TrajectorySample end = brake->at(brake->endTime());
  EXPECT_LT(end.velocity_W.norm(), 1e-6);
  EXPECT_GT(end.position_W.x(), moving.position_W.x());  // stops ahead, not in place
  // A blocked braking path: keep the current trajectory.
  EXPECT_FALSE(hold(current, moving, 0.2, config, kNothingFree).has_value());

  const MotionStart at_rest{20.0, Vec3(1, 1, 1), Vec3::Zero(), 0.3};
  const std::optional<Trajectory> hover = hold(Trajectory{}, at_rest, 0.2, config, kNothingFree);
  ASSERT_TRUE(hover.has_value());
  EXPECT_EQ(hover->at(25.0).position_W, at_rest.position_W);
  EXPECT_DOUBLE_EQ(hover->at(25.0).yaw_rad, 0.3);
}

}  // namespace
}  // namespace stem::motion
