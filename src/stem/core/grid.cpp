#include "stem/core/grid.h"

#include <algorithm>

#include "stem/core/error.h"

namespace stem {

IndexBox IndexBox::merged(const IndexBox& other) const {
  if (empty()) return other;
  if (other.empty()) return *this;
  return {min.cwiseMin(other.min), max.cwiseMax(other.max)};
}

IndexBox IndexBox::intersected(const IndexBox& other) const {
  return {min.cwiseMax(other.min), max.cwiseMin(other.max)};
}

IndexBox IndexBox::inflated(int margin) const {
  if (empty()) return *this;
  return {min.array() - margin, max.array() + margin};
}

void IndexBox::extend(const Index3& i) {
  if (empty()) {
    min = i;
    max = i.array() + 1;
    return;
  }
  min = min.cwiseMin(i);
  max = max.cwiseMax(Index3(i.array() + 1));
}

GridGeometry::GridGeometry(const AlignedBox& bounds, double resolution_m) {
  checkField(std::isfinite(resolution_m) && resolution_m > 0, "GridGeometry", "resolution_m",
             resolution_m, "must be finite and > 0 m");
  if (!bounds.isValid()) {
    fail("GridGeometry: map bounds must be finite with max > min on every axis, got min (",
         bounds.min.transpose(), ") max (", bounds.max.transpose(), ")");
  }
  const Vec3 counts = (bounds.size() / resolution_m).array().ceil();
  if (counts.prod() > 2147483647.0) {
    fail("GridGeometry: ", counts.x(), " x ", counts.y(), " x ", counts.z(),
         " voxels exceed the limit of 2^31; increase resolution_m or shrink the bounds");
  }
  origin_ = bounds.min;
  resolution_ = resolution_m;
  inv_resolution_ = 1.0 / resolution_m;
  dims_ = counts.cast<int>();
}

IndexBox GridGeometry::indexBoxOf(const AlignedBox& box) const {
  // A box edge within kIndexTolerance voxels of a voxel boundary lies on it: 2.8 m / 0.1 m is
  // 28.000000000000004 in floating point and must give 28 voxels, not 29.
  constexpr double kIndexTolerance = 1e-9;
  const Index3 lo = Index3(
      (((box.min - origin_) * inv_resolution_).array() + kIndexTolerance).floor().cast<int>());
  const Index3 hi = Index3(
      (((box.max - origin_) * inv_resolution_).array() - kIndexTolerance).ceil().cast<int>());
  return IndexBox{lo, hi}.intersected(indexBounds());
}

}  // namespace stem
