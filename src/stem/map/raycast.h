#pragma once
// Voxel traversal of a line segment (Amanatides & Woo, "A fast voxel traversal algorithm for ray
// tracing", 1987), using the true continuous direction of the segment.
//
// Coordinates: the traversal works in *grid units* g = (p_W - origin) / resolution, so voxel index
// i covers [i, i + 1) on every axis (see GridGeometry). Helpers convert world points.
//
// Contract (tested against a slow reference in tests/map/raycast_test.cpp): the iterator visits
// every voxel whose interior the segment crosses, each exactly once, in order of increasing
// distance from the start; the first voxel is floor(start), the last is floor(end); consecutive
// voxels are face neighbours; the number of visited voxels is |end - start|_1 + 1 in voxel index
// space. Segments that graze an edge or a corner exactly may pick either neighbour of the corner.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "stem/core/error.h"
#include "stem/core/grid.h"
#include "stem/core/types.h"

namespace stem::map {

/// Iterator over the voxels of a segment, start voxel first, end voxel last. Cheap to construct, no
/// allocation. Usage: `for (VoxelRayIterator it(a, b); !it.done(); it.next()) use(it.index());`
class VoxelRayIterator {
 public:
  /// Segment from `start_grid` to `end_grid` in grid units. Both must be finite (asserted).
  VoxelRayIterator(const Vec3& start_grid, const Vec3& end_grid) {
    STEM_ASSERT(start_grid.allFinite() && end_grid.allFinite(), "ray end points must be finite");
    const Vec3 direction = end_grid - start_grid;
    int cell[3];
    int step[3];
    int remaining[3];
    double t_max[3];
    double t_delta[3];
    int total = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const int from = floorToInt(start_grid[axis]);
      const int to = floorToInt(end_grid[axis]);
      cell[axis] = from;
      const int delta = to - from;
      step[axis] = delta > 0 ? 1 : (delta < 0 ? -1 : 0);
      remaining[axis] = delta > 0 ? delta : -delta;
      total += remaining[axis];
      const double abs_dir = std::abs(direction[axis]);
      if (step[axis] == 0 || abs_dir == 0.0) {  // no boundary to cross on this axis
        t_max[axis] = kInfinity;
        t_delta[axis] = kInfinity;
      } else {
        const double boundary = step[axis] > 0 ? from + 1.0 : static_cast<double>(from);
        t_max[axis] = std::abs(boundary - start_grid[axis]) / abs_dir;
        t_delta[axis] = 1.0 / abs_dir;
      }
    }
    // Scalars (not arrays) so that an inlined iterator lives in registers.
    x_ = cell[0], y_ = cell[1], z_ = cell[2];
    sx_ = step[0], sy_ = step[1], sz_ = step[2];
    rx_ = remaining[0], ry_ = remaining[1], rz_ = remaining[2];
    tx_ = t_max[0], ty_ = t_max[1], tz_ = t_max[2];
    dx_ = t_delta[0], dy_ = t_delta[1], dz_ = t_delta[2];
    left_ = total + 1;
  }

  /// Convenience: world-frame segment on `geometry`.
  VoxelRayIterator(const GridGeometry& geometry, const Vec3& from_W, const Vec3& to_W)
      : VoxelRayIterator((from_W - geometry.origin()) / geometry.resolution(),
                         (to_W - geometry.origin()) / geometry.resolution()) {}

  /// True once every voxel has been visited.
  bool done() const { return left_ <= 0; }
  /// Current voxel index (valid while !done()). Not clipped to any grid.
  Index3 index() const { return Index3(x_, y_, z_); }
  /// Number of voxels still to visit, the current one included.
  int remaining() const { return left_; }
  /// True when the current voxel is the last one (the end voxel).
  bool atEnd() const { return left_ == 1; }

  /// Advances to the next voxel along the segment: across the nearest voxel face, ties going to
  /// the lowest axis. An axis that reached the end voxel's coordinate gets t = inf, which
  /// guarantees termination exactly in the end voxel despite rounding.
  void next() {
    --left_;
    if (left_ <= 0) return;
    if (tx_ <= ty_ && tx_ <= tz_) {
      x_ += sx_;
      tx_ = --rx_ == 0 ? kInfinity : tx_ + dx_;
      last_axis_ = 0;
    } else if (ty_ <= tz_) {
      y_ += sy_;
      ty_ = --ry_ == 0 ? kInfinity : ty_ + dy_;
      last_axis_ = 1;
    } else {
      z_ += sz_;
      tz_ = --rz_ == 0 ? kInfinity : tz_ + dz_;
      last_axis_ = 2;
    }
  }
  /// Axis (0, 1, 2) of the last step, -1 before the first; the step went by stepSign(axis).
  int lastAxis() const { return last_axis_; }
  int stepSign(int axis) const { return axis == 0 ? sx_ : (axis == 1 ? sy_ : sz_); }

 private:
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();
  /// static_cast<int>(std::floor(v)) for finite v in the int range, without the libm call.
  static int floorToInt(double v) {
    const int t = static_cast<int>(v);  // truncates towards zero
    return t - (v < static_cast<double>(t) ? 1 : 0);
  }
  int x_ = 0, y_ = 0, z_ = 0;
  int sx_ = 0, sy_ = 0, sz_ = 0;
  int rx_ = 0, ry_ = 0, rz_ = 0;
  double tx_ = 0, ty_ = 0, tz_ = 0;
  double dx_ = 0, dy_ = 0, dz_ = 0;
  int left_ = 0;
  int last_axis_ = -1;
};

/// Calls `visit(const Index3&)` for every voxel of the segment in order (grid units). `visit`
/// returns true to continue, false to stop. Returns true when the traversal ran to the end voxel.
template <typename Visitor>
bool forEachVoxelOnSegment(const Vec3& start_grid, const Vec3& end_grid, Visitor&& visit) {
  for (VoxelRayIterator it(start_grid, end_grid); !it.done(); it.next()) {
    if (!visit(it.index())) return false;
  }
  return true;
}

/// Clips the segment [a, b] to the closed box `box` (Liang-Barsky). Returns false when the segment
/// misses the box; otherwise updates a and b to the clipped end points. Inputs must be finite.
inline bool clipSegmentToBox(const AlignedBox& box, Vec3& a, Vec3& b) {
  double t0 = 0.0;
  double t1 = 1.0;
  const Vec3 d = b - a;
  for (int axis = 0; axis < 3; ++axis) {
    if (d[axis] == 0.0) {
      if (a[axis] < box.min[axis] || a[axis] > box.max[axis]) return false;
      continue;
    }
    double ta = (box.min[axis] - a[axis]) / d[axis];
    double tb = (box.max[axis] - a[axis]) / d[axis];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  const Vec3 a0 = a;
  a = a0 + t0 * d;
  b = a0 + t1 * d;
  return true;
}

}  // namespace stem::map
