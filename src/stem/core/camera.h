#pragma once
// Pinhole camera model in the optical frame C (z forward, x right, y down), no distortion.

#include <optional>

#include "stem/core/types.h"

namespace stem {

/// Pinhole intrinsics plus the usable depth range. Pixel (u, v) has its centre at (u + 0.5, v + 0.5)
/// in the convention of cx, cy; we follow the common "pixel index = coordinate" rule: the ray of
/// pixel (u, v) goes through ((u - cx) / fx, (v - cy) / fy, 1).
struct CameraIntrinsics {
  double fx = 427.75729;  ///< focal length along u [px] (RealSense D455 at 848 x 480)
  double fy = 427.75729;  ///< focal length along v [px]
  double cx = 422.86578;  ///< principal point u [px]
  double cy = 242.46154;  ///< principal point v [px]
  int width = 848;        ///< image width [px]
  int height = 480;       ///< image height [px]
  double min_range_m = 0.2;  ///< depths below this are invalid
  double max_range_m = 3.0;  ///< sensing range used by the planner (STEM's 3 m)

  /// Throws stem::Error naming the field when a value is out of range.
  void validate() const;

  /// Unnormalised ray direction of pixel (u, v) in C, with z = 1.
  Vec3 pixelRay(double u, double v) const { return Vec3((u - cx) / fx, (v - cy) / fy, 1.0); }
  /// Projects a point in C to pixel coordinates; nullopt behind the camera or outside the image.
  std::optional<Vec2> project(const Vec3& p_C) const;
  /// True when p_C projects into the image and its depth (z) is within [min_range_m, max_range_m].
  bool isInFrustum(const Vec3& p_C) const;
  /// Horizontal and vertical half field of view [rad].
  double halfFovX() const;
  double halfFovY() const;
};

}  // namespace stem
