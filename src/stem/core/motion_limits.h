#pragma once
// The vehicle's dynamic limits, one struct for everything that plans, prices or checks motion:
// the trajectory generator (motion), the travel-time matrix and the local refinement (planner,
// route) and the simulator's limit check (sim). SI units.

#include <string_view>

namespace stem {

/// Dynamic limits shared by every method (paper: v_max 0.5 m/s, a_max 0.5 m/s^2, omega_max
/// 0.7 rad/s).
struct MotionLimits {
  double max_speed_m_s = 0.5;          ///< v_max [m/s], finite and > 0
  double max_acceleration_m_s2 = 0.5;  ///< a_max [m/s^2], finite and > 0
  double max_yaw_rate_rad_s = 0.7;     ///< omega_max [rad/s], finite and > 0

  /// Throws stem::Error naming `<owner>.max_speed_m_s` (etc.; e.g. owner
  /// "TrajectoryConfig.limits"), its value and the accepted range.
  void validate(std::string_view owner = "MotionLimits") const;
};

}  // namespace stem
