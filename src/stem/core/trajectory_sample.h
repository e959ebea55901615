#pragma once
// One state of a time-parameterised vehicle trajectory, shared by the planner's trajectories
// (motion::Trajectory) and the simulator's reference (sim::Trajectory). World frame W, SI units.

#include "stem/core/types.h"

namespace stem {

struct TrajectorySample {
  double t_s = 0.0;  ///< absolute time [s], the episode clock
  Vec3 position_W = Vec3::Zero();
  Vec3 velocity_W = Vec3::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
};

}  // namespace stem
