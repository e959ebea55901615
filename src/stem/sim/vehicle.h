#pragma once
// The simulated MAV: follows a time-parameterised trajectory as a tracking controller would (exact
// tracking by default, optional first-order lag), measures what it actually flew and records every
// violation of the dynamic limits. World frame W, SI units.

#include <functional>
#include <string>
#include <vector>

#include "stem/core/motion_limits.h"
#include "stem/core/pose.h"
#include "stem/core/trajectory_sample.h"

namespace stem::sim {

/// One sample of a planned trajectory (the type shared with the planner, core/trajectory_sample.h).
using TrajectorySample = stem::TrajectorySample;

/// A trajectory over [startTime(), endTime()]: either samples (position and yaw interpolated
/// linearly between them, yaw along the shorter arc) or a callback pose(t). Before the start it
/// reports the first sample, after the end the last one with zero velocity (hover).
class Trajectory {
 public:
  Trajectory() = default;
  /// Throws stem::Error unless the samples are finite and strictly increasing in time.
  explicit Trajectory(std::vector<TrajectorySample> samples);
  /// A callback defined on [t_begin_s, t_end_s] (t_end >= t_begin, both finite).
  Trajectory(std::function<TrajectorySample(double)> sample_at, double t_begin_s, double t_end_s);

  /// Rest-to-rest straight segments through `waypoints` starting at time t0_s: trapezoidal speed
  /// profiles within v_max / a_max, yaw turned at a constant rate <= omega_max during each segment;
  /// sampled every sample_dt_s.
  static Trajectory throughWaypoints(const std::vector<Pose>& waypoints, double t0_s, double v_max,
                                     double a_max, double omega_max, double sample_dt_s = 0.01);

  bool empty() const { return samples_.empty() && !sample_at_; }
  double startTime() const { return t_begin_; }
  double endTime() const { return t_end_; }
  TrajectorySample at(double t_s) const;

 private:
  std::vector<TrajectorySample> samples_;
  std::function<TrajectorySample(double)> sample_at_;
  double t_begin_ = 0.0, t_end_ = 0.0;
};

struct VehicleConfig {
  /// The limits every flown step is checked against (core/motion_limits.h).
  MotionLimits limits;
  /// Relative tolerance before a value counts as a violation (absorbs the finite differences),
  /// in [0, 1).
  double limit_tolerance = 0.02;
  /// 0 = exact tracking; > 0 = first-order lag of position and yaw with this time constant [s].
  double lag_time_constant_s = 0.0;
  /// Collision sphere radius [m].
  double radius_m = 0.2;
  void validate() const;
};

/// What the vehicle actually flew at time t_s (velocities are finite differences over the last
/// step).
struct VehicleState {
  double t_s = 0.0;
  Vec3 position_W = Vec3::Zero();
  Vec3 velocity_W = Vec3::Zero();
  Vec3 acceleration_W = Vec3::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  Pose pose() const { return Pose{position_W, yaw_rad}; }
};

enum class LimitKind { kVelocity, kAcceleration, kYawRate };
const char* toString(LimitKind kind);

/// One interval of consecutive steps exceeding a limit.
struct LimitViolation {
  LimitKind kind = LimitKind::kVelocity;
  double t_begin_s = 0.0;
  double t_end_s = 0.0;
  double peak = 0.0;  ///< largest |value| in the interval (m/s, m/s^2 or rad/s)
  double limit = 0.0;
  Vec3 position_W = Vec3::Zero();  ///< where it began
};

class Vehicle {
 public:
  Vehicle(const VehicleConfig& config, const Pose& start, double t0_s = 0.0);

  /// Replaces the reference trajectory from now on (an empty one means hover where you are).
  void setTrajectory(Trajectory trajectory);
  const Trajectory& trajectory() const { return trajectory_; }
  /// Advances by dt_s (> 0): follows the reference, updates state, path length and violations.
  void step(double dt_s);

  const VehicleState& state() const { return state_; }
  double pathLength() const { return path_length_m_; }
  const std::vector<LimitViolation>& violations() const { return violations_; }
  const VehicleConfig& config() const { return config_; }

 private:
  void check(LimitKind kind, double value, double limit);

  VehicleConfig config_;
  Trajectory trajectory_;
  VehicleState state_;
  Pose hover_;
  double path_length_m_ = 0.0;
  int steps_ = 0;
  std::vector<LimitViolation> violations_;
  bool active_[3] = {false, false, false};
};

}  // namespace stem::sim
