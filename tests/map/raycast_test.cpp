#include "stem/map/raycast.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "stem/core/random.h"

namespace stem {
namespace {

struct Crossing {
  Index3 index;
  double t_enter;
};

/// Slow obvious reference: every voxel in the bounding box of the segment whose interior the
/// segment crosses (slab test, positive length), sorted by entry parameter. Returns false when the
/// segment passes within `tolerance` of a voxel edge in an ambiguous way (grazing), so the caller
/// can skip such rays.
bool referenceTraversal(const Vec3& a, const Vec3& b, std::vector<Crossing>& out) {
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

std::vector<Index3> traverse(const Vec3& a, const Vec3& b) {
  std::vector<Index3> visited;
  forEachVoxelOnSegment(a, b, [&](const Index3& i) {
    visited.push_back(i);
    return true;
  });
  return visited;
}

TEST(VoxelRayIterator, MatchesSlowReferenceOnRandomRays) {
  Random random(12345);
  std::vector<Crossing> reference;
  int compared = 0;
  for (int n = 0; n < 5000; ++n) {
    const double scale = n % 3 == 0 ? 2.0 : 20.0;  // short and long rays
    const Vec3 a(random.uniform(-scale, scale), random.uniform(-scale, scale),
                 random.uniform(-scale, scale));
    Vec3 b = a + Vec3(random.normal(), random.normal(), random.normal()) * scale * 0.5;
    if (n % 10 == 0) b.z() = a.z();  // axis-parallel components
    if (n % 20 == 0) b.y() = a.y();
    if (!referenceTraversal(a, b, reference)) continue;
    ++compared;
    const std::vector<Index3> visited = traverse(a, b);
    ASSERT_EQ(visited.size(), reference.size()) << "ray " << n;
    for (std::size_t k = 0; k < visited.size(); ++k) {
      ASSERT_EQ(visited[k], reference[k].index) << "ray " << n << " step " << k;
    }
  }
  EXPECT_GT(compared, 4500);
}

TEST(VoxelRayIterator, VisitsEachVoxelOnceAsFaceNeighboursEndingInEndVoxel) {
  Random random(99);
  for (int n = 0; n < 2000; ++n) {
    const Vec3 a(random.uniform(-5, 5), random.uniform(-5, 5), random.uniform(-5, 5));
    // Include grid-aligned end points (integer coordinates) which stress the rounding.
    Vec3 b(random.uniform(-5, 5), random.uniform(-5, 5), random.uniform(-5, 5));
    if (n % 2 == 0) b = b.array().round();
    const std::vector<Index3> visited = traverse(a, b);
    ASSERT_FALSE(visited.empty());
    EXPECT_EQ(visited.front(), Index3(a.array().floor().cast<int>()));
    EXPECT_EQ(visited.back(), Index3(b.array().floor().cast<int>()));
    const Index3 span = visited.back() - visited.front();
    EXPECT_EQ(static_cast<int>(visited.size()), span.cwiseAbs().sum() + 1);
    for (std::size_t k = 1; k < visited.size(); ++k) {
      EXPECT_EQ((visited[k] - visited[k - 1]).cwiseAbs().sum(), 1);
    }
  }
}

TEST(VoxelRayIterator, SingleVoxelAndStop) {
  EXPECT_EQ(traverse(Vec3(0.2, 0.2, 0.2), Vec3(0.7, 0.9, 0.1)).size(), 1u);
  int count = 0;
  const bool completed = forEachVoxelOnSegment(Vec3(0.5, 0.5, 0.5), Vec3(10.5, 0.5, 0.5),
                                               [&](const Index3&) { return ++count < 3; });
  EXPECT_FALSE(completed);
  EXPECT_EQ(count, 3);
}

TEST(ClipSegmentToBox, ClipsAndRejects) {
  const AlignedBox box{Vec3::Zero(), Vec3::Ones()};
  Vec3 a(-1, 0.5, 0.5);
  Vec3 b(2, 0.5, 0.5);
  ASSERT_TRUE(clipSegmentToBox(box, a, b));
  EXPECT_NEAR(a.x(), 0.0, 1e-12);
  EXPECT_NEAR(b.x(), 1.0, 1e-12);
  Vec3 c(-1, 2, 0.5);
  Vec3 d(2, 2, 0.5);
  EXPECT_FALSE(clipSegmentToBox(box, c, d));
}

}  // namespace
}  // namespace stem
