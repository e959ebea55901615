#pragma once
// Basic linear-algebra aliases shared by every module. All quantities are SI (m, s, rad).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace stem {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Index3 = Eigen::Vector3i;  ///< integer voxel coordinates
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
/// Rigid transform. Named T_A_B: maps coordinates in frame B into frame A (p_A = T_A_B * p_B).
using Transform = Eigen::Isometry3d;

inline constexpr double kPi = 3.14159265358979323846;

/// Wraps an angle to (-pi, pi].
double wrapAngle(double angle_rad);
/// Smallest absolute difference between two angles, in [0, pi].
double angleDistance(double a_rad, double b_rad);

}  // namespace stem
