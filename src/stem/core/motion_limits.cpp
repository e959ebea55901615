#include "stem/core/motion_limits.h"

#include <cmath>
#include <string>

#include "stem/core/error.h"

namespace stem {

void MotionLimits::validate(std::string_view owner) const {
  const std::string prefix(owner);
  checkField(std::isfinite(max_speed_m_s) && max_speed_m_s > 0, prefix, "max_speed_m_s",
             max_speed_m_s, "must be finite and > 0 m/s");
  checkField(std::isfinite(max_acceleration_m_s2) && max_acceleration_m_s2 > 0, prefix,
             "max_acceleration_m_s2", max_acceleration_m_s2, "must be finite and > 0 m/s^2");
  checkField(std::isfinite(max_yaw_rate_rad_s) && max_yaw_rate_rad_s > 0, prefix,
             "max_yaw_rate_rad_s", max_yaw_rate_rad_s, "must be finite and > 0 rad/s");
}

}  // namespace stem
