#include "stem/map/occupancy_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "map/slow_reference.h"
#include "stem/core/error.h"
#include "stem/core/random.h"

namespace stem {
namespace {

AlignedBox box(const Vec3& lo, const Vec3& hi) { return AlignedBox{lo, hi}; }

/// The tests below check the map's own geometry rules: inflation by the radius alone, no floor.
map::OccupancyConfig exactInflation() {
  map::OccupancyConfig c;
  c.inflation_margin_voxels = 0;
  c.floor_is_solid = false;
  return c;
}

map::OccupancyGrid makeGrid(map::OccupancyConfig config = exactInflation()) {
  return map::OccupancyGrid(config, box(Vec3(-5, -5, -1), Vec3(5, 5, 3)),
                            box(Vec3(-4, -4, 0), Vec3(4, 4, 2)));
}

TEST(OccupancyConfig, DefaultsAndPresetValidate) {
  EXPECT_NO_THROW(map::OccupancyConfig{}.validate());
  const map::OccupancyConfig original = map::OccupancyConfig::stemOriginal();
  EXPECT_NO_THROW(original.validate());
  EXPECT_DOUBLE_EQ(original.p_hit, 0.68);
  EXPECT_DOUBLE_EQ(original.p_miss, 0.48);
  EXPECT_DOUBLE_EQ(original.p_max, 0.99);
  EXPECT_DOUBLE_EQ(original.p_occ, 0.70);
  EXPECT_NEAR(map::OccupancyConfig{}.logOddsHit(), 0.6190, 1e-4);
  EXPECT_NEAR(map::OccupancyConfig{}.logOddsMin(), -1.9924, 1e-4);
  EXPECT_NEAR(map::OccupancyConfig{}.logOddsMax(), 2.1972, 1e-4);
  EXPECT_NEAR(map::OccupancyConfig{}.logOddsOccupied(), 1.3863, 1e-4);
  // 0.2 m radius = 2 voxels, plus one voxel for a surface anywhere inside its voxel.
  EXPECT_EQ(map::OccupancyConfig{}.inflationVoxels(), 3);
  EXPECT_EQ(exactInflation().inflationVoxels(), 2);
}

TEST(OccupancyConfig, RejectsBadValuesNamingTheField) {
  auto expectError = [](map::OccupancyConfig c, const std::string& field) {
    try {
      c.validate();
      ADD_FAILURE() << "expected an error for " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("OccupancyConfig." + field), std::string::npos)
          << e.what();
    }
  };
  map::OccupancyConfig c;
  c.resolution_m = 0.0;
  expectError(c, "resolution_m");
  c = {};
  c.resolution_m = -0.1;
  expectError(c, "resolution_m");
  c = {};
  c.p_hit = 0.4;
  expectError(c, "p_hit");
  c = {};
  c.p_miss = 0.6;
  expectError(c, "p_miss");
  c = {};
  c.p_min = 0.85;
  expectError(c, "p_min");
  c = {};
  c.p_max = 0.7;
  expectError(c, "p_max");
  c = {};
  c.pixel_skip = 0;
  expectError(c, "pixel_skip");
  c = {};
  c.max_ray_length_m = std::numeric_limits<double>::quiet_NaN();
  expectError(c, "max_ray_length_m");
  c = {};
  c.resolution_m = 0.0;
  EXPECT_THROW(makeGrid(c), Error);
}

TEST(OccupancyGrid, StartsUnknownAndRejectsBadBoxes) {
  const map::OccupancyGrid grid = makeGrid();
  EXPECT_EQ(grid.geometry().dims(), Index3(100, 100, 40));
  EXPECT_EQ(grid.explorationCounts().total, 80 * 80 * 20);
  EXPECT_EQ(grid.explorationCounts().known, 0);
  EXPECT_TRUE(grid.isUnknown(Vec3(0, 0, 0)));
  EXPECT_EQ(grid.state(Vec3(50, 0, 0)), map::VoxelState::kOutside);
  EXPECT_EQ(grid.state(Index3(-1, 0, 0)), map::VoxelState::kOutside);
  EXPECT_FALSE(grid.isInflatedOccupied(Vec3(50, 0, 0)));
  EXPECT_THROW(
      map::OccupancyGrid({}, box(Vec3(0, 0, 0), Vec3(1, 1, 1)), box(Vec3(0, 0, 0), Vec3(2, 1, 1))),
      Error);
  EXPECT_THROW(
      map::OccupancyGrid({}, box(Vec3(0, 0, 0), Vec3(1, 1, 1)), box(Vec3(0, 0, 0), Vec3(0, 1, 1))),
      Error);
  EXPECT_THROW(
      map::OccupancyGrid({}, box(Vec3(0, 0, 0), Vec3(-1, 1, 1)), box(Vec3(0, 0, 0), Vec3(1, 1, 1))),
      Error);
}

TEST(OccupancyGrid, SetStateKeepsCountsAndInflation) {
  map::OccupancyGrid grid = makeGrid();  // an exact write: no obstacle memory (remember_obstacles)
  const Index3 c = grid.geometry().positionToIndex(Vec3(0.05, 0.05, 1.05));
  grid.setState(c, map::VoxelState::kOccupied);
  EXPECT_TRUE(grid.isOccupied(c));
  EXPECT_EQ(grid.explorationCounts().occupied, 1);
  EXPECT_EQ(grid.explorationCounts().known, 1);
  EXPECT_TRUE(grid.isInflatedOccupied(Index3(c + Index3(2, -2, 2))));
  EXPECT_FALSE(grid.isInflatedOccupied(Index3(c + Index3(3, 0, 0))));
  grid.setState(c, map::VoxelState::kFree);
  EXPECT_EQ(grid.explorationCounts().occupied, 0);
  EXPECT_EQ(grid.explorationCounts().free, 1);
  EXPECT_FALSE(grid.isInflatedOccupied(c));
  grid.setState(c, map::VoxelState::kUnknown);
  EXPECT_EQ(grid.explorationCounts().known, 0);
  EXPECT_THROW(grid.setState(Index3(-1, 0, 0), map::VoxelState::kFree), Error);
  EXPECT_THROW(grid.setState(c, map::VoxelState::kOutside), Error);
}

TEST(OccupancyGrid, NearUnknownCountsTheClearanceCube) {
  map::OccupancyGrid grid = makeGrid();
  const GridGeometry& g = grid.geometry();
  const Index3 c = g.positionToIndex(Vec3(0.05, 0.05, 1.05));
  const int k = grid.config().unknownClearanceVoxels();  // 0.2 m radius = 2 voxels
  ASSERT_EQ(k, 2);
  EXPECT_TRUE(grid.isNearUnknownAt(g.indexToAddress(c)));  // everything starts unknown
  for (int dx = -k; dx <= k; ++dx)
    for (int dy = -k; dy <= k; ++dy)
      for (int dz = -k; dz <= k; ++dz)
        grid.setState(c + Index3(dx, dy, dz), map::VoxelState::kFree);
  EXPECT_FALSE(grid.isNearUnknownAt(g.indexToAddress(c)));
  // Its neighbours see unknown voxels just beyond the known cube.
  EXPECT_TRUE(grid.isNearUnknownAt(g.indexToAddress(c + Index3(1, 0, 0))));
  // Occupied is known: it inflates, but it is not unknown.
  grid.setState(c + Index3(k, -k, k), map::VoxelState::kOccupied);
  EXPECT_FALSE(grid.isNearUnknownAt(g.indexToAddress(c)));
  grid.setState(c + Index3(-k, 0, k), map::VoxelState::kUnknown);
  EXPECT_TRUE(grid.isNearUnknownAt(g.indexToAddress(c)));
  grid.setState(c + Index3(-k, 0, k), map::VoxelState::kFree);
  EXPECT_FALSE(grid.isNearUnknownAt(g.indexToAddress(c)));

  map::OccupancyConfig untracked = exactInflation();
  untracked.track_unknown_clearance = false;
  const map::OccupancyGrid off = makeGrid(untracked);
  EXPECT_FALSE(off.isNearUnknownAt(g.indexToAddress(c)));
}

TEST(OccupancyGrid, VoxelMemoryGrowsWithTheWrittenVoxelsNotWithTheMap) {
  // 100 x 100 x 10 m at 0.1 m: 1e8 voxels, 1.3 GB as dense arrays of 13 bytes per voxel.
  map::OccupancyGrid grid(exactInflation(), box(Vec3(0, 0, 0), Vec3(100, 100, 10)),
                          box(Vec3(0, 0, 0), Vec3(100, 100, 10)));
  const GridGeometry& g = grid.geometry();
  ASSERT_EQ(g.numVoxels(), 100'000'000);
  EXPECT_LT(grid.voxelMemoryBytes(), std::size_t{8'000'000});  // page tables only
  EXPECT_TRUE(grid.isNearUnknownAt(g.indexToAddress(Index3(0, 0, 0))));
  // A known 1 m cube in the map's corner: its corner voxel's clearance cube is clipped by the map
  // border, so it is no longer near unknown space (the counts of new pages are the clipped ones).
  const int k = grid.config().unknownClearanceVoxels();
  for (int x = 0; x < 10; ++x)
    for (int y = 0; y < 10; ++y)
      for (int z = 0; z < 10; ++z) grid.setState(Index3(x, y, z), map::VoxelState::kFree);
  EXPECT_FALSE(grid.isNearUnknownAt(g.indexToAddress(Index3(0, 0, 0))));
  EXPECT_FALSE(grid.isNearUnknownAt(g.indexToAddress(Index3(9 - k, 9 - k, 9 - k))));
  EXPECT_TRUE(grid.isNearUnknownAt(g.indexToAddress(Index3(10 - k, 0, 0))));
  EXPECT_TRUE(grid.isUnknown(Index3(50, 50, 50)));
  EXPECT_LT(grid.voxelMemoryBytes(), std::size_t{10'000'000});
}

TEST(OccupancyGrid, CastRayRules) {
  map::OccupancyGrid grid = makeGrid();
  const GridGeometry& g = grid.geometry();
  // A free corridor along x at y = z = 0.05 + 1.
  for (int x = 0; x < 100; ++x) grid.setState(Index3(x, 50, 20), map::VoxelState::kFree);
  const Vec3 a = g.indexToPosition(Index3(10, 50, 20));
  const Vec3 b = g.indexToPosition(Index3(90, 50, 20));
  EXPECT_FALSE(grid.castRay(a, b).blocked);
  grid.setState(Index3(60, 50, 20), map::VoxelState::kOccupied);
  map::RayCastResult r = grid.castRay(a, b);
  EXPECT_TRUE(r.blocked);
  EXPECT_EQ(r.blocking_index, Index3(60, 50, 20));
  EXPECT_EQ(r.blocking_state, map::VoxelState::kOccupied);
  // Inflation blocks 2 voxels earlier under the inflated rule.
  r = grid.castRay(a, b, map::RayBlocking::kInflatedOrUnknown);
  EXPECT_EQ(r.blocking_index, Index3(58, 50, 20));
  // A ray off the corridor sees unknown space: blocked for occupied-or-unknown, clear for occupied.
  const Vec3 c = g.indexToPosition(Index3(10, 60, 20));
  r = grid.castRay(a, c);
  EXPECT_TRUE(r.blocked);
  EXPECT_EQ(r.blocking_state, map::VoxelState::kUnknown);
  EXPECT_FALSE(grid.castRay(a, c, map::RayBlocking::kOccupied).blocked);
  // End voxel exclusion: casting to the occupied voxel itself.
  const Vec3 target = g.indexToPosition(Index3(60, 50, 20));
  EXPECT_TRUE(grid.castRay(a, target).blocked);
  EXPECT_FALSE(grid.castRay(a, target, map::RayBlocking::kOccupiedOrUnknown, false).blocked);
  // Leaving the map blocks; non-finite input blocks.
  r = grid.castRay(a, Vec3(a.x(), 100.0, a.z()), map::RayBlocking::kOccupied);
  EXPECT_TRUE(r.blocked);
  EXPECT_EQ(r.blocking_state, map::VoxelState::kOutside);
  EXPECT_TRUE(grid.castRay(Vec3(100, 0, 0), a, map::RayBlocking::kOccupied).blocked);
  EXPECT_TRUE(grid.castRay(a, Vec3(std::nan(""), 0, 0), map::RayBlocking::kOccupied).blocked);
}

TEST(OccupancyGrid, CastRayMatchesSlowReferenceOnRandomMaps) {
  map::OccupancyGrid grid({}, box(Vec3(-1, -1, 0), Vec3(1, 1, 1)),
                          box(Vec3(-1, -1, 0), Vec3(1, 1, 1)));
  const GridGeometry& g = grid.geometry();
  Random random(31);
  for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
    const double r = random.uniform();
    if (r < 0.85) {
      grid.setState(g.addressToIndex(a), map::VoxelState::kFree);
    } else if (r < 0.88) {
      grid.setState(g.addressToIndex(a), map::VoxelState::kOccupied);
    }  // else unknown
  }
  const map::RayBlocking rules[] = {map::RayBlocking::kOccupiedOrUnknown,
                                    map::RayBlocking::kInflatedOrUnknown,
                                    map::RayBlocking::kOccupied, map::RayBlocking::kInflated};
  auto blocks = [&](const Index3& i, map::RayBlocking rule) {
    if (!g.contains(i)) return true;
    switch (rule) {
      case map::RayBlocking::kOccupiedOrUnknown:
        return !grid.isFree(i);
      case map::RayBlocking::kInflatedOrUnknown:
        return grid.isInflatedOccupied(i) || grid.isUnknown(i);
      case map::RayBlocking::kOccupied:
        return grid.isOccupied(i);
      case map::RayBlocking::kInflated:
        return grid.isInflatedOccupied(i);
    }
    return true;
  };
  std::vector<test::Crossing> reference;
  int compared = 0;
  int blocked = 0;
  for (int n = 0; n < 3000; ++n) {
    // Mostly inside the map, sometimes leaving it.
    const Vec3 from(random.uniform(-0.99, 0.99), random.uniform(-0.99, 0.99),
                    random.uniform(0.01, 0.99));
    const Vec3 to = from + Vec3(random.normal(), random.normal(), random.normal()) * 0.4;
    const Vec3 from_g = (from - g.origin()) / g.resolution();
    const Vec3 to_g = (to - g.origin()) / g.resolution();
    if (!test::referenceTraversal(from_g, to_g, reference)) continue;
    const map::RayBlocking rule = rules[n % 4];
    const bool check_end = n % 3 != 0;
    map::RayCastResult expected;
    for (std::size_t k = 0; k < reference.size(); ++k) {
      const Index3& i = reference[k].index;
      if (k + 1 == reference.size() && !check_end && g.contains(i)) break;
      if (blocks(i, rule)) {
        expected.blocked = true;
        expected.blocking_index = i;
        expected.blocking_state = grid.state(i);
        break;
      }
    }
    const map::RayCastResult actual = grid.castRay(from, to, rule, check_end);
    ++compared;
    blocked += actual.blocked ? 1 : 0;
    ASSERT_EQ(actual.blocked, expected.blocked) << "ray " << n;
    if (expected.blocked) {
      ASSERT_EQ(actual.blocking_index, expected.blocking_index) << "ray " << n;
      ASSERT_EQ(actual.blocking_state, expected.blocking_state) << "ray " << n;
    }
  }
  EXPECT_GT(compared, 2800);
  EXPECT_GT(blocked, 300);
  EXPECT_LT(blocked, compared - 300);
}

}  // namespace
}  // namespace stem
