#pragma once
// Slow obvious reference for voxel traversal (tests only).

#include <algorithm>
#include <cmath>
#include <vector>

#include "stem/core/types.h"

namespace stem::test {

struct Crossing {
  Index3 index;
  double t_enter;
};

/// Slow obvious reference: every voxel in the bounding box of the segment whose interior the
/// segment crosses (slab test, positive length), sorted by entry parameter. Returns false when the
/// segment passes within `tolerance` of a voxel edge in an ambiguous way (grazing), so the caller
/// can skip such rays.
inline bool referenceTraversal(const Vec3& a, const Vec3& b, std::vector<Crossing>& out) {
  constexpr double kTolerance = 1e-7;
  out.clear();
  const Vec3 d = b - a;
  const Index3 lo = a.cwiseMin(b).array().floor().cast<int>();
  const Index3 hi = a.cwiseMax(b).array().floor().cast<int>();
  for (int x = lo.x(); x <= hi.x(); ++x) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const Index3 i(x, y, z);
        double t0 = 0.0;
        double t1 = 1.0;
        for (int axis = 0; axis < 3; ++axis) {
          const double cell_lo = i[axis];
          const double cell_hi = i[axis] + 1.0;
          if (d[axis] == 0.0) {
            if (a[axis] < cell_lo || a[axis] >= cell_hi) t1 = -1.0;
            continue;
          }
          double ta = (cell_lo - a[axis]) / d[axis];
          double tb = (cell_hi - a[axis]) / d[axis];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        const double length = (t1 - t0) * d.norm();
        if (std::abs(length) < kTolerance) return false;  // grazing: ambiguous
        if (t1 > t0) out.push_back({i, t0});
      }
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Crossing& l, const Crossing& r) { return l.t_enter < r.t_enter; });
  for (std::size_t k = 1; k < out.size(); ++k) {
    if (out[k].t_enter - out[k - 1].t_enter < kTolerance) return false;  // passes near an edge
  }
  return true;
}

}  // namespace stem::test
