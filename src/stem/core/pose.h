#pragma once
// Vehicle pose: position and yaw in the world frame W (z up). Roll and pitch are zero for a
// hovering MAV; full rotations are carried by stem::Transform where needed (camera mounting).

#include <string>

#include "stem/core/types.h"

namespace stem {

/// Pose of the body frame B in the world frame W: position in metres, yaw about +z in radians.
struct Pose {
  Vec3 position_W = Vec3::Zero();
  double yaw_rad = 0.0;

  /// T_W_B: maps body coordinates into the world frame.
  Transform toTransform() const;
  /// Keeps the translation and the yaw of `T_W_B` (roll and pitch are dropped).
  static Pose fromTransform(const Transform& T_W_B);
  /// True when every component is finite.
  bool isFinite() const;
  std::string toString() const;
};

/// Rotation that maps optical-frame coordinates (z forward, x right, y down) into body
/// coordinates (x forward, y left, z up).
Mat3 opticalToBodyRotation();

/// Camera mounting T_B_C from a translation in the body frame; the optical axis looks along body +x.
Transform cameraMount(const Vec3& t_B_C);

}  // namespace stem
