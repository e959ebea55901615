#include "stem/core/grid.h"

#include <gtest/gtest.h>

#include "stem/core/error.h"
#include "stem/core/random.h"

namespace stem {
namespace {

TEST(GridGeometry, PositionIndexAddressRoundTrip) {
  const GridGeometry grid(AlignedBox{Vec3(-1.0, -2.0, 0.0), Vec3(3.0, 2.0, 1.5)}, 0.1);
  EXPECT_EQ(grid.dims(), Index3(40, 40, 15));
  Random random(7);
  for (int n = 0; n < 10000; ++n) {
    const Index3 i(static_cast<int>(random.uniformInt(0, 39)),
                   static_cast<int>(random.uniformInt(0, 39)),
                   static_cast<int>(random.uniformInt(0, 14)));
    const VoxelAddress a = grid.indexToAddress(i);
    ASSERT_GE(a, 0);
    ASSERT_LT(a, grid.numVoxels());
    ASSERT_EQ(grid.addressToIndex(a), i);
    ASSERT_EQ(grid.positionToIndex(grid.indexToPosition(i)), i);
  }
}

TEST(GridGeometry, HalfOpenBoundsAndNegativeCoordinates) {
  const GridGeometry grid(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.5);
  EXPECT_EQ(grid.positionToIndex(Vec3(-0.01, 0, 0)).x(), -1);
  EXPECT_FALSE(grid.contains(Vec3(-0.01, 0.2, 0.2)));
  EXPECT_TRUE(grid.contains(Vec3(0.0, 0.0, 0.0)));
  EXPECT_FALSE(grid.contains(Vec3(1.0, 0.2, 0.2)));
  EXPECT_FALSE(grid.contains(Vec3(std::nan(""), 0.2, 0.2)));
}

TEST(GridGeometry, EqualWhenTheVoxelsAreTheSame) {
  const GridGeometry a(AlignedBox{Vec3(0, 0, 0), Vec3(2, 3, 1)}, 0.1);
  EXPECT_EQ(a, GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(2, 3, 1)}, 0.1));
  EXPECT_NE(a, GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(2, 3, 1)}, 0.2));      // resolution
  EXPECT_NE(a, GridGeometry(AlignedBox{Vec3(0.1, 0, 0), Vec3(2.1, 3, 1)}, 0.1));  // origin
  EXPECT_NE(a, GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(2, 3, 2)}, 0.1));      // dimensions
}

TEST(GridGeometry, RejectsBadResolutionAndBounds) {
  EXPECT_THROW(GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.0), Error);
  EXPECT_THROW(GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, -0.1), Error);
  EXPECT_THROW(GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, std::nan("")), Error);
  EXPECT_THROW(GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(-1, 1, 1)}, 0.1), Error);
  EXPECT_THROW(GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(1e6, 1e6, 1e6)}, 0.01), Error);
}

TEST(IndexBox, MergeIntersectInflate) {
  const IndexBox a{Index3(0, 0, 0), Index3(2, 2, 2)};
  const IndexBox b{Index3(1, 1, 1), Index3(4, 3, 2)};
  EXPECT_EQ(a.merged(b).max, Index3(4, 3, 2));
  EXPECT_EQ(a.intersected(b).volume(), 1);
  EXPECT_TRUE(a.intersected(IndexBox{Index3(5, 5, 5), Index3(6, 6, 6)}).empty());
  EXPECT_EQ(a.inflated(1).min, Index3(-1, -1, -1));
  EXPECT_EQ(IndexBox{}.merged(a).min, a.min);
  IndexBox grown{};
  grown.extend(Index3(3, 4, 5));
  EXPECT_TRUE(grown.contains(Index3(3, 4, 5)));
  EXPECT_EQ(grown.volume(), 1);
}

TEST(GridGeometry, IndexBoxOfClipsToGrid) {
  const GridGeometry grid(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.1);
  const IndexBox box = grid.indexBoxOf(AlignedBox{Vec3(-5, 0.25, 0.25), Vec3(0.35, 0.45, 9)});
  EXPECT_EQ(box.min, Index3(0, 2, 2));
  EXPECT_EQ(box.max, Index3(4, 5, 10));
}

TEST(GridGeometry, IndexBoxOfIgnoresRoundingAtVoxelBoundaries) {
  // With the origin at -0.2 m, (2.6 + 0.2) * 10 is 28.000000000000004 and (1.4 + 0.2) * 10 is
  // 15.999999999999998 in floating point: both edges lie on voxel boundaries and must not add a
  // layer (cave-gen's box top used to get one).
  const GridGeometry grid(AlignedBox{Vec3(-0.2, -0.2, -0.2), Vec3(3, 3, 3)}, 0.1);
  ASSERT_GT((2.6 + 0.2) * 10.0, 28.0);
  ASSERT_LT((1.4 + 0.2) * 10.0, 16.0);
  const IndexBox box = grid.indexBoxOf(AlignedBox{Vec3(1.4, 1.4, 1.4), Vec3(2.6, 2.6, 2.6)});
  EXPECT_EQ(box.min, Index3(16, 16, 16));
  EXPECT_EQ(box.max, Index3(28, 28, 28));
  // Off a boundary by more than the tolerance, the overlapping voxel still counts.
  const IndexBox wider = grid.indexBoxOf(AlignedBox{Vec3(1.39, 1.4, 1.4), Vec3(2.61, 2.6, 2.6)});
  EXPECT_EQ(wider.min.x(), 15);
  EXPECT_EQ(wider.max.x(), 29);
}

}  // namespace
}  // namespace stem
