#include "stem/map/priority_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stem/core/error.h"
#include "stem/map/occupancy_grid.h"

namespace stem {
namespace {

const AlignedBox kMap{Vec3(-2, -2, 0), Vec3(2, 2, 2)};

struct Fixture {
  map::OccupancyGrid occupancy{map::OccupancyConfig{}, kMap, kMap};
  const GridGeometry& g = occupancy.geometry();
  Index3 wall = g.positionToIndex(Vec3(1.05, 0.05, 1.05));
  Vec3 wall_W = g.indexToPosition(wall);
  Fixture() { occupancy.setState(wall, map::VoxelState::kOccupied); }
};

TEST(PriorityConfig, ValidatesAndPresets) {
  EXPECT_NO_THROW(map::PriorityConfig{}.validate());
  EXPECT_NO_THROW(map::PriorityConfig::stemOriginal().validate());
  map::PriorityConfig c;
  c.alpha = 0.0;
  EXPECT_THROW(c.validate(), Error);
  c.alpha = 1.5;
  EXPECT_THROW(c.validate(), Error);
  c = {};
  c.p_max = 0.5;
  EXPECT_THROW(c.validate(), Error);
  EXPECT_DOUBLE_EQ(map::PriorityConfig{}.alpha, 0.9);
  EXPECT_DOUBLE_EQ(map::PriorityConfig{}.p_max, 8.0);
}

TEST(PriorityGrid, NeverObservedIsDistinctFromPriorityOne) {
  Fixture f;
  map::PriorityGrid grid({}, f.g);
  EXPECT_FALSE(grid.isObserved(f.wall));
  EXPECT_EQ(grid.priority(f.wall), map::PriorityGrid::kNoPriority);
  grid.integrate({{f.wall_W, 1.0f}}, f.occupancy);
  EXPECT_TRUE(grid.isObserved(f.wall));
  EXPECT_FLOAT_EQ(grid.priority(f.wall), 1.0f);
  EXPECT_NE(grid.priority(f.wall), map::PriorityGrid::kNoPriority);
  EXPECT_EQ(grid.numObserved(), 1);
  EXPECT_EQ(grid.priority(Vec3(50, 0, 0)), map::PriorityGrid::kNoPriority);
}

TEST(PriorityGrid, UpdateRuleIsExponentialAverage) {
  Fixture f;
  map::PriorityGrid grid({}, f.g);
  grid.integrate({{f.wall_W, 8.0f}}, f.occupancy);
  EXPECT_FLOAT_EQ(grid.priority(f.wall), 8.0f);  // first observation sets p = p_w
  grid.integrate({{f.wall_W, 2.0f}}, f.occupancy);
  EXPECT_FLOAT_EQ(grid.priority(f.wall), 0.1f * 8.0f + 0.9f * 2.0f);
  grid.integrate({{f.wall_W, 4.0f}}, f.occupancy);
  EXPECT_NEAR(grid.priority(f.wall), 0.1 * (0.8 + 1.8) + 0.9 * 4.0, 1e-5);
  // Several points in one voxel in one cloud: averaged, one update.
  grid.integrate({{f.wall_W, 2.0f}, {f.wall_W + Vec3(0.02, 0.0, 0.0), 6.0f}}, f.occupancy);
  EXPECT_NEAR(grid.priority(f.wall), 0.1 * (0.26 + 3.6) + 0.9 * 4.0, 1e-5);
  EXPECT_EQ(grid.lastUpdateStats().voxels_updated, 1);
}

TEST(PriorityGrid, OriginalPresetUpdatesPerPointFromZero) {
  Fixture f;
  map::PriorityGrid grid(map::PriorityConfig::stemOriginal(), f.g);
  grid.integrate({{f.wall_W, 8.0f}}, f.occupancy);
  EXPECT_FLOAT_EQ(grid.priority(f.wall), 0.9f * 8.0f);  // 7.2 as in the original code
  grid.integrate({{f.wall_W, 2.0f}, {f.wall_W, 2.0f}}, f.occupancy);
  const float once = 0.1f * 7.2f + 0.9f * 2.0f;
  EXPECT_FLOAT_EQ(grid.priority(f.wall), 0.1f * once + 0.9f * 2.0f);
}

TEST(PriorityGrid, SkipsInvalidOutsideAndNonOccupiedAndClamps) {
  Fixture f;
  map::PriorityGrid grid({}, f.g);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const map::PriorityCloud cloud = {
      {f.wall_W, 0.0f},                     // no label
      {f.wall_W, nan},                      // invalid priority
      {Vec3(std::nan(""), 0, 0), 3.0f},     // invalid position
      {Vec3(10, 0, 0), 3.0f},               // outside the map
      {f.wall_W + Vec3(-0.1, 0, 0), 3.0f},  // unknown voxel, not occupied
  };
  const IndexBox box = grid.integrate(cloud, f.occupancy);
  EXPECT_TRUE(box.empty());
  EXPECT_EQ(grid.numObserved(), 0);
  EXPECT_EQ(grid.lastUpdateStats().points_invalid, 3);
  EXPECT_EQ(grid.lastUpdateStats().points_outside, 1);
  EXPECT_EQ(grid.lastUpdateStats().points_not_occupied, 1);
  grid.integrate({{f.wall_W, 100.0f}}, f.occupancy);
  EXPECT_FLOAT_EQ(grid.priority(f.wall), 8.0f);
  // only_occupied = false updates any voxel.
  map::PriorityConfig any;
  any.only_occupied = false;
  map::PriorityGrid open(any, f.g);
  const IndexBox b = open.integrate({{f.wall_W + Vec3(-0.1, 0, 0), 3.0f}}, f.occupancy);
  EXPECT_EQ(b.volume(), 1);
  EXPECT_FLOAT_EQ(open.priority(Index3(f.wall - Index3(1, 0, 0))), 3.0f);
  // Geometry mismatch.
  map::OccupancyGrid other(map::OccupancyConfig{}, AlignedBox{Vec3(-1, -1, 0), Vec3(1, 1, 1)},
                           AlignedBox{Vec3(-1, -1, 0), Vec3(1, 1, 1)});
  EXPECT_THROW(grid.integrate({}, other), Error);
}

TEST(PriorityGrid, LocalSectionIsBoundedAndMatchesQueries) {
  Fixture f;
  map::PriorityGrid grid({}, f.g);
  grid.setPriority(f.wall, 5.0f);
  grid.setPriority(Index3(0, 0, 0), 2.0f);  // far corner, outside the section
  const map::PrioritySection section = grid.localSection(f.wall_W, Vec3(0.5, 0.5, 0.3));
  EXPECT_TRUE(section.box.contains(f.wall));
  EXPECT_FALSE(section.box.contains(Index3(0, 0, 0)));
  EXPECT_EQ(static_cast<std::int64_t>(section.values.size()), section.box.volume());
  EXPECT_LE(section.box.volume(), 11 * 11 * 7);
  EXPECT_FLOAT_EQ(section.at(f.wall), 5.0f);
  int observed = 0;
  grid.forEachObserved(section.box, [&](const Index3& i, float p) {
    ++observed;
    EXPECT_EQ(i, f.wall);
    EXPECT_FLOAT_EQ(p, 5.0f);
  });
  EXPECT_EQ(observed, 1);
  for (int x = section.box.min.x(); x < section.box.max.x(); ++x) {
    for (int y = section.box.min.y(); y < section.box.max.y(); ++y) {
      for (int z = section.box.min.z(); z < section.box.max.z(); ++z) {
        ASSERT_EQ(section.at(Index3(x, y, z)), grid.priority(Index3(x, y, z)));
      }
    }
  }
  // Clipped at the map border; bad arguments throw.
  const map::PrioritySection corner = grid.localSection(Vec3(-2, -2, 0), Vec3(0.3, 0.3, 0.3));
  EXPECT_EQ(corner.box.min, Index3(0, 0, 0));
  EXPECT_THROW(grid.localSection(Vec3(0, 0, 0), Vec3(-1, 1, 1)), Error);
  EXPECT_THROW(grid.localSection(Vec3(std::nan(""), 0, 0), Vec3(1, 1, 1)), Error);
  EXPECT_THROW(grid.setPriority(f.wall, 0.5f), Error);
  EXPECT_THROW(grid.setPriority(Index3(-1, 0, 0), 2.0f), Error);
  grid.setPriority(f.wall, map::PriorityGrid::kNoPriority);
  EXPECT_EQ(grid.numObserved(), 1);
}

}  // namespace
}  // namespace stem
