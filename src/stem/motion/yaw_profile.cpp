#include "stem/motion/yaw_profile.h"

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"
#include "stem/core/types.h"

namespace stem::motion {

double stepYaw(double yaw, double desired, double max_step) {
  const double error = wrapAngle(desired - yaw);
  return wrapAngle(yaw + std::clamp(error, -max_step, max_step));
}

void finishYawAtRest(std::vector<TrajectorySample>& samples, double goal_yaw_rad,
                     double omega_rad_s, double dt_s) {
  STEM_ASSERT(!samples.empty(), "finishYawAtRest on an empty trajectory");
  while (std::abs(wrapAngle(goal_yaw_rad - samples.back().yaw_rad)) > 1e-9) {
    TrajectorySample hold = samples.back();
    hold.t_s += dt_s;
    hold.velocity_W.setZero();
    hold.yaw_rad = stepYaw(hold.yaw_rad, goal_yaw_rad, omega_rad_s * dt_s);
    samples.push_back(hold);
  }
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    samples[i].yaw_rate_rad_s = wrapAngle(samples[i + 1].yaw_rad - samples[i].yaw_rad) /
                                (samples[i + 1].t_s - samples[i].t_s);
  }
  samples.back().yaw_rate_rad_s = 0.0;
}

}  // namespace stem::motion
