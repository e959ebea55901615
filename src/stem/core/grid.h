#pragma once
// Dense voxel grid geometry: position (world frame, m) <-> index (integer voxel coordinates) <->
// address (linear offset into flat per-voxel arrays). Address layout: x-major, z fastest:
// address = (x * ny + y) * nz + z.

#include <cmath>
#include <cstdint>

#include "stem/core/types.h"

namespace stem {

/// Axis-aligned box in the world frame [m]. Membership is half-open: min <= p < max.
struct AlignedBox {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();

  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() < max.array()).all();
  }
  bool isValid() const {
    return min.allFinite() && max.allFinite() && (max.array() > min.array()).all();
  }
  Vec3 size() const { return max - min; }
  Vec3 center() const { return 0.5 * (min + max); }
};

/// Integer index box, half-open: min <= i < max on every axis. Empty when any max <= min.
struct IndexBox {
  Index3 min = Index3::Zero();
  Index3 max = Index3::Zero();

  bool empty() const { return (max.array() <= min.array()).any(); }
  bool contains(const Index3& i) const {
    return (i.array() >= min.array()).all() && (i.array() < max.array()).all();
  }
  std::int64_t volume() const {
    if (empty()) return 0;
    const Index3 d = max - min;
    return static_cast<std::int64_t>(d.x()) * d.y() * d.z();
  }
  /// Smallest box containing both (an empty operand is ignored).
  IndexBox merged(const IndexBox& other) const;
  /// Intersection (possibly empty).
  IndexBox intersected(const IndexBox& other) const;
  /// Grown by `margin` voxels on every side.
  IndexBox inflated(int margin) const;
  /// Grows to contain `i`.
  void extend(const Index3& i);
};

using VoxelAddress = std::int64_t;

/// Geometry of a dense grid: origin (world position of the min corner of voxel (0,0,0)),
/// resolution (voxel edge [m]) and the number of voxels per axis.
class GridGeometry {
 public:
  GridGeometry() = default;
  /// Covers `bounds` with cubic voxels of `resolution_m`; the count per axis is ceil(size / r).
  /// Throws stem::Error for resolution <= 0, invalid bounds or more than 2^31 voxels.
  GridGeometry(const AlignedBox& bounds, double resolution_m);

  double resolution() const { return resolution_; }
  const Vec3& origin() const { return origin_; }
  const Index3& dims() const { return dims_; }
  std::int64_t numVoxels() const {
    return static_cast<std::int64_t>(dims_.x()) * dims_.y() * dims_.z();
  }
  /// Metric bounds actually covered (a multiple of the resolution).
  AlignedBox bounds() const { return {origin_, origin_ + dims_.cast<double>() * resolution_}; }
  IndexBox indexBounds() const { return {Index3::Zero(), dims_}; }
  /// The same voxels: equal dimensions, origin and resolution (compared exactly).
  bool operator==(const GridGeometry& other) const {
    return dims_ == other.dims_ && origin_ == other.origin_ && resolution_ == other.resolution_;
  }

  Index3 positionToIndex(const Vec3& p_W) const {
    return ((p_W - origin_) * inv_resolution_).array().floor().cast<int>();
  }
  /// Centre of the voxel.
  Vec3 indexToPosition(const Index3& i) const {
    return origin_ + (i.cast<double>().array() + 0.5).matrix() * resolution_;
  }
  VoxelAddress indexToAddress(const Index3& i) const {
    return (static_cast<VoxelAddress>(i.x()) * dims_.y() + i.y()) * dims_.z() + i.z();
  }
  Index3 addressToIndex(VoxelAddress a) const {
    const int z = static_cast<int>(a % dims_.z());
    a /= dims_.z();
    const int y = static_cast<int>(a % dims_.y());
    return Index3(static_cast<int>(a / dims_.y()), y, z);
  }
  bool contains(const Index3& i) const {
    return (i.array() >= 0).all() && (i.array() < dims_.array()).all();
  }
  /// True for finite positions inside the covered bounds.
  bool contains(const Vec3& p_W) const { return p_W.allFinite() && contains(positionToIndex(p_W)); }
  /// Index box of the voxels overlapping a metric box, clipped to the grid. Edges within 1e-9
  /// voxels of a voxel boundary count as on it (no extra layer from floating-point rounding).
  IndexBox indexBoxOf(const AlignedBox& box) const;

 private:
  Vec3 origin_ = Vec3::Zero();
  double resolution_ = 1.0;
  double inv_resolution_ = 1.0;
  Index3 dims_ = Index3::Zero();
};

}  // namespace stem
