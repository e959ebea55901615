#include "stem/core/pose.h"

#include <cmath>
#include <sstream>

namespace stem {

Transform Pose::toTransform() const {
  Transform T_W_B = Transform::Identity();
  T_W_B.linear() = Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  T_W_B.translation() = position_W;
  return T_W_B;
}

Pose Pose::fromTransform(const Transform& T_W_B) {
  const Vec3 x_axis = T_W_B.linear().col(0);
  return Pose{T_W_B.translation(), std::atan2(x_axis.y(), x_axis.x())};
}

bool Pose::isFinite() const { return position_W.allFinite() && std::isfinite(yaw_rad); }

std::string Pose::toString() const {
  std::ostringstream out;
  out << "(" << position_W.x() << ", " << position_W.y() << ", " << position_W.z() << ", yaw "
      << yaw_rad << ")";
  return out.str();
}

Mat3 opticalToBodyRotation() {
  Mat3 R_B_C;
  // Columns are the optical axes expressed in the body frame: x_C = -y_B, y_C = -z_B, z_C = x_B.
  R_B_C << 0, 0, 1,  //
      -1, 0, 0,      //
      0, -1, 0;
  return R_B_C;
}

Transform cameraMount(const Vec3& t_B_C) {
  Transform T_B_C = Transform::Identity();
  T_B_C.linear() = opticalToBodyRotation();
  T_B_C.translation() = t_B_C;
  return T_B_C;
}

}  // namespace stem
