#pragma once
// A tiny exact ray tracer for mapping tests and benchmarks: an optional closed room (the inside of
// an axis-aligned box) plus solid axis-aligned boxes. Depth images are rendered exactly (slab
// intersection), so the expected voxels of a depth integration can be computed independently.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/grid.h"
#include "stem/core/image.h"
#include "stem/core/types.h"

namespace stem::test {

struct AnalyticScene {
  std::optional<AlignedBox> room;  ///< seen from inside: the ray exits through a wall
  std::vector<AlignedBox> solids;  ///< seen from outside

  /// Smallest t > 0 with origin + t * dir on a surface, or +inf.
  double intersect(const Vec3& origin, const Vec3& dir) const {
    double best = std::numeric_limits<double>::infinity();
    if (room) {
      for (int axis = 0; axis < 3; ++axis) {
        if (dir[axis] == 0.0) continue;
        const double wall = dir[axis] > 0 ? room->max[axis] : room->min[axis];
        const double t = (wall - origin[axis]) / dir[axis];
        if (t > 0) best = std::min(best, t);
      }
    }
    for (const AlignedBox& box : solids) {
      double t0 = 0.0;
      double t1 = std::numeric_limits<double>::infinity();
      bool miss = false;
      for (int axis = 0; axis < 3 && !miss; ++axis) {
        if (dir[axis] == 0.0) {
          miss = origin[axis] < box.min[axis] || origin[axis] > box.max[axis];
          continue;
        }
        double ta = (box.min[axis] - origin[axis]) / dir[axis];
        double tb = (box.max[axis] - origin[axis]) / dir[axis];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        miss = t0 > t1;
      }
      if (!miss && t0 > 0) best = std::min(best, t0);
    }
    return best;
  }

  /// Depth image (z along the optical axis) from T_W_C; pixels without a surface get 0 ("no
  /// return").
  DepthImage render(const CameraIntrinsics& intrinsics, const Transform& T_W_C) const {
    DepthImage depth(intrinsics.width, intrinsics.height, 0.0f);
    const Mat3 R = T_W_C.linear();
    const Vec3 o = T_W_C.translation();
    for (int v = 0; v < intrinsics.height; ++v) {
      for (int u = 0; u < intrinsics.width; ++u) {
        // pixelRay has z = 1, so the ray parameter equals the depth.
        const double t = intersect(o, R * intrinsics.pixelRay(u, v));
        if (std::isfinite(t)) depth.at(u, v) = static_cast<float>(t);
      }
    }
    return depth;
  }
};

/// T_W_C of a camera at `position_W` looking along world +x rotated by `yaw_rad` about z (level).
inline Transform levelCamera(const Vec3& position_W, double yaw_rad) {
  Mat3 R_B_C;
  R_B_C << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical (z fwd, x right, y down) -> body (x fwd, z up)
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix() * R_B_C;
  T.translation() = position_W;
  return T;
}

}  // namespace stem::test
