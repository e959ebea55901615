#include "stem/map/raycast.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "map/slow_reference.h"
#include "stem/core/random.h"

namespace stem {
namespace {

using test::Crossing;
using test::referenceTraversal;

std::vector<Index3> traverse(const Vec3& a, const Vec3& b) {
  std::vector<Index3> visited;
  map::forEachVoxelOnSegment(a, b, [&](const Index3& i) {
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

TEST(VoxelRayIterator, StartsAndEndsInTheFloorVoxelOfIntegerAndNegativeCoordinates) {
  // The traversal's own floor (no libm call) must agree with std::floor on integers, -0.0 and
  // values just off them, on both sides of zero.
  const double values[] = {-3.0, -2.5, -1.0, -1e-12, -0.0, 0.0, 1e-12, 0.999999999, 1.0, 2.5, 7.0};
  for (double a : values) {
    for (double b : values) {
      const Vec3 start(a, b, -a);
      const Vec3 end(b + 0.25, a, b);
      const std::vector<Index3> visited = traverse(start, end);
      ASSERT_FALSE(visited.empty());
      EXPECT_EQ(visited.front(), Index3(start.array().floor().cast<int>())) << a << " " << b;
      EXPECT_EQ(visited.back(), Index3(end.array().floor().cast<int>())) << a << " " << b;
    }
  }
}

TEST(VoxelRayIterator, SingleVoxelAndStop) {
  EXPECT_EQ(traverse(Vec3(0.2, 0.2, 0.2), Vec3(0.7, 0.9, 0.1)).size(), 1u);
  int count = 0;
  const bool completed = map::forEachVoxelOnSegment(Vec3(0.5, 0.5, 0.5), Vec3(10.5, 0.5, 0.5),
                                                    [&](const Index3&) { return ++count < 3; });
  EXPECT_FALSE(completed);
  EXPECT_EQ(count, 3);
}

TEST(ClipSegmentToBox, ClipsAndRejects) {
  const AlignedBox box{Vec3::Zero(), Vec3::Ones()};
  Vec3 a(-1, 0.5, 0.5);
  Vec3 b(2, 0.5, 0.5);
  ASSERT_TRUE(map::clipSegmentToBox(box, a, b));
  EXPECT_NEAR(a.x(), 0.0, 1e-12);
  EXPECT_NEAR(b.x(), 1.0, 1e-12);
  Vec3 c(-1, 2, 0.5);
  Vec3 d(2, 2, 0.5);
  EXPECT_FALSE(map::clipSegmentToBox(box, c, d));
}

}  // namespace
}  // namespace stem
