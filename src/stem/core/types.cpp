#include "stem/core/types.h"

#include <cmath>

namespace stem {

double wrapAngle(double angle_rad) {
  double wrapped = std::fmod(angle_rad + kPi, 2.0 * kPi);
  if (wrapped <= 0.0) wrapped += 2.0 * kPi;
  return wrapped - kPi;
}

double angleDistance(double a_rad, double b_rad) { return std::abs(wrapAngle(a_rad - b_rad)); }

}  // namespace stem
