#pragma once
// Yaw helpers shared by the trajectory planners (trajectory.cpp, fly_through.cpp). Angles in
// radians, times in seconds, world frame W.

#include <vector>

#include "stem/core/trajectory_sample.h"

namespace stem::motion {

/// Rate-limited yaw: one step from `yaw` towards `desired` of at most `max_step` [rad].
double stepYaw(double yaw, double desired, double max_step);

/// Ends a sampled trajectory with `goal_yaw_rad`: appends samples at rest, `dt_s` apart, turning
/// at `omega_rad_s` until the goal yaw is reached, then sets every sample's yaw rate from the yaw
/// differences (the last one 0). `samples` must not be empty.
void finishYawAtRest(std::vector<TrajectorySample>& samples, double goal_yaw_rad,
                     double omega_rad_s, double dt_s);

}  // namespace stem::motion
