#pragma once
// Time-parameterised trajectories for the MAV (fuel_spec.md §5.9): a waypoint path (from grid A*
// and shortcutting) is smoothed at its corners by quadratic blends, given a speed profile within
// v_max and a_max that starts from the current velocity and ends at rest, and a yaw profile within
// omega_max that looks along the motion and turns to the goal yaw during the last part.
// All quantities are in the world frame W, SI units.

#include <functional>
#include <vector>

#include "stem/core/motion_limits.h"
#include "stem/core/trajectory_sample.h"
#include "stem/core/types.h"

namespace stem::motion {

struct TrajectoryConfig {
  MotionLimits limits;            ///< stem::MotionLimits (core/motion_limits.h)
  double sample_period_s = 0.05;  ///< spacing of the stored samples
  double corner_blend_m = 0.4;    ///< largest distance from a corner at which its blend starts
  double path_step_m = 0.02;      ///< arc-length step of the speed profile
  /// Fraction of a_max given to the tangential and to the normal acceleration each; their vector
  /// sum stays below a_max (sqrt(2) * 0.6 = 0.85).
  double acceleration_share = 0.6;
  double look_ahead_s = 2.0;  ///< the camera looks at the point this far ahead along the path
  double relax_time_s = 1.0;  ///< the last part of the trajectory where yaw turns to the goal yaw
  /// Fly-through mode (motion/fly_through.h): planMotion flies through every leg's end at speed
  /// instead of planning to the first leg's end only. Off keeps planTrajectory's behaviour. On by
  /// default: shared by every method (issue 13).
  bool fly_through = true;
  /// Fly-through: largest distance [m] between a viewpoint and the blended curve passing it.
  double pass_tolerance_m = 0.1;
  /// Fly-through: fraction of a_max available to the normal (turning) acceleration; the
  /// tangential acceleration uses what the normal part leaves of a_max.
  double normal_share = 0.8;
  void validate() const;
};

/// One state of the trajectory at time t_s (absolute, same clock as the episode).
using TrajectorySample = stem::TrajectorySample;

/// A sampled trajectory; between samples position is cubic Hermite, yaw linear. Before the first
/// sample it holds the first state, after the last it holds the last state at rest.
class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(std::vector<TrajectorySample> samples);

  bool empty() const { return samples_.empty(); }
  double startTime() const { return samples_.empty() ? 0.0 : samples_.front().t_s; }
  double endTime() const { return samples_.empty() ? 0.0 : samples_.back().t_s; }
  double duration() const { return endTime() - startTime(); }
  /// State at time t_s (clamped to the trajectory; requires !empty()).
  TrajectorySample at(double t_s) const;
  /// Acceleration [m/s^2, W] of the interpolated position at t_s (zero outside the trajectory).
  Vec3 accelerationAt(double t_s) const;
  /// Path length [m] from the samples.
  double length() const;
  const std::vector<TrajectorySample>& samples() const { return samples_; }
  /// Keeps the samples up to t_s and ends there (the state at t_s becomes the last sample).
  Trajectory truncatedAt(double t_s) const;

 private:
  std::vector<TrajectorySample> samples_;
};

/// True when the straight segment a -> b is collision-free (the caller's map decides how).
using SegmentFreeFn = std::function<bool(const Vec3& a_W, const Vec3& b_W)>;

/// Start state of a new trajectory.
struct MotionStart {
  double t_s = 0.0;
  Vec3 position_W = Vec3::Zero();
  Vec3 velocity_W = Vec3::Zero();
  double yaw_rad = 0.0;
  /// Acceleration [m/s^2, W] at t_s (e.g. Trajectory::accelerationAt of the current trajectory).
  /// planTrajectory ignores it; planFlyThrough checks it is finite (see fly_through.h).
  Vec3 acceleration_W = Vec3::Zero();
};

/// Builds a trajectory from start.position_W through `waypoints` (the first waypoint may equal the
/// start position; consecutive duplicates are dropped) ending at rest at the last waypoint with
/// yaw `goal_yaw_rad`. Corner blends are only used where `is_free` accepts the blended curve,
/// otherwise the vehicle slows to a stop at the corner. A non-zero start velocity is continued
/// along its direction for its stopping distance before the path, so velocity is continuous; that
/// prefix is checked with `is_free` and dropped (with a stop) when blocked. An empty waypoint list
/// or a single waypoint equal to the start gives a rotation in place. Throws stem::Error for
/// non-finite input; the returned trajectory respects the limits of `config` by construction.
Trajectory planTrajectory(const MotionStart& start, const std::vector<Vec3>& waypoints,
                          double goal_yaw_rad, const TrajectoryConfig& config,
                          const SegmentFreeFn& is_free);

/// Largest speed, acceleration (finite differences of velocity) and yaw rate over the samples,
/// for checking limits in tests and in the simulator.
struct TrajectoryExtremes {
  double max_speed_m_s = 0.0;
  double max_acceleration_m_s2 = 0.0;
  double max_yaw_rate_rad_s = 0.0;
};
TrajectoryExtremes measureExtremes(const Trajectory& trajectory);

}  // namespace stem::motion
