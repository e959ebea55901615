#include "stem/motion/astar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>

#include "stem/core/error.h"
#include "stem/core/random.h"
#include "stem/motion/path_shortening.h"

namespace stem::motion {
namespace {

/// 2 x 2 x 1 m map (20 x 20 x 10 voxels), all free, no inflation.
map::OccupancyGrid freeGrid(double inflation_m = 0.0) {
  map::OccupancyConfig c;
  c.inflation_radius_m = inflation_m;
  c.inflation_margin_voxels = 0;  // these tests place obstacles voxel by voxel
  c.floor_is_solid = false;
  map::OccupancyGrid grid(c, {Vec3(0, 0, 0), Vec3(2, 2, 1)}, {Vec3(0, 0, 0), Vec3(2, 2, 1)});
  const Index3 d = grid.geometry().dims();
  for (int x = 0; x < d.x(); ++x)
    for (int y = 0; y < d.y(); ++y)
      for (int z = 0; z < d.z(); ++z) grid.setState(Index3(x, y, z), map::VoxelState::kFree);
  return grid;
}

Vec3 centre(const map::OccupancyGrid& grid, const Index3& i) {
  return grid.geometry().indexToPosition(i);
}

/// Exhaustive Dijkstra over the same 26-connected lattice [m].
double dijkstra(const map::OccupancyGrid& grid, const Index3& s, const Index3& t,
                UnknownPolicy unknown) {
  const GridGeometry& g = grid.geometry();
  std::vector<double> dist(static_cast<std::size_t>(g.numVoxels()),
                           std::numeric_limits<double>::infinity());
  using Item = std::pair<double, VoxelAddress>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[static_cast<std::size_t>(g.indexToAddress(s))] = 0;
  q.push({0.0, g.indexToAddress(s)});
  while (!q.empty()) {
    auto [d, a] = q.top();
    q.pop();
    if (d > dist[static_cast<std::size_t>(a)]) continue;
    const Index3 i = g.addressToIndex(a);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Index3 j(i.x() + dx, i.y() + dy, i.z() + dz);
          if (!isTraversable(grid, j, unknown, true)) continue;
          bool corner_blocked = false;  // the whole spanned cube must be traversable
          for (int ex = std::min(0, dx); ex <= std::max(0, dx); ++ex)
            for (int ey = std::min(0, dy); ey <= std::max(0, dy); ++ey)
              for (int ez = std::min(0, dz); ez <= std::max(0, dz); ++ez)
                if (!isTraversable(grid, Index3(i.x() + ex, i.y() + ey, i.z() + ez), unknown, true))
                  corner_blocked = true;
          if (corner_blocked) continue;
          const double nd = d + std::sqrt(double(dx * dx + dy * dy + dz * dz));
          const VoxelAddress b = g.indexToAddress(j);
          if (nd < dist[static_cast<std::size_t>(b)]) {
            dist[static_cast<std::size_t>(b)] = nd;
            q.push({nd, b});
          }
        }
  }
  return dist[static_cast<std::size_t>(g.indexToAddress(t))] * g.resolution();
}

TEST(GridAStar, OptimalAgainstExhaustiveDijkstraOnRandomGrids) {
  Random rng(11);
  AStarConfig config;
  config.straight_line_shortcut = false;
  GridAStar astar(config);
  int with_path = 0;
  int without = 0;
  for (int trial = 0; trial < 40; ++trial) {
    map::OccupancyGrid grid = freeGrid();
    const Index3 d = grid.geometry().dims();
    for (int k = 0; k < 900; ++k) {
      const Index3 i(static_cast<int>(rng.uniformInt(0, d.x() - 1)),
                     static_cast<int>(rng.uniformInt(0, d.y() - 1)),
                     static_cast<int>(rng.uniformInt(0, d.z() - 1)));
      grid.setState(i, rng.bernoulli(0.7) ? map::VoxelState::kOccupied : map::VoxelState::kUnknown);
    }
    // A wall with one hole in half of the trials.
    if (trial % 2 == 0) {
      for (int y = 0; y < d.y(); ++y)
        for (int z = 0; z < d.z(); ++z)
          if (!(y == 3 && z == 2 && trial % 4 == 0))
            grid.setState(Index3(10, y, z), map::VoxelState::kOccupied);
    }
    Index3 s(1, 1, 1), t(18, 17, 8);
    grid.setState(s, map::VoxelState::kFree);
    grid.setState(t, map::VoxelState::kFree);
    for (UnknownPolicy policy :
         {UnknownPolicy::kBlocked, UnknownPolicy::kOptimistic, UnknownPolicy::kClear})
      for (int pocket : {0, 50, 100000}) {  // off; backward search then forward; backward only
        AStarConfig c = config;
        c.unknown = policy;
        c.goal_pocket_expansions = pocket;
        GridAStar search(c);
        const PathResult r = search.search(grid, centre(grid, s), centre(grid, t));
        const double ref = dijkstra(grid, s, t, policy);
        if (std::isinf(ref)) {
          EXPECT_EQ(r.status, PathStatus::kNoPath) << trial;
          ++without;
          continue;
        }
        ++with_path;
        ASSERT_TRUE(r.ok()) << toString(r.status);
        EXPECT_NEAR(r.lattice_cost_m, ref, 1e-9) << trial;
        EXPECT_NEAR(r.length_m, ref, 1e-9);  // start and goal are voxel centres here
        for (std::size_t k = 0; k < r.path_W.size(); ++k) {
          const Index3 i = grid.geometry().positionToIndex(r.path_W[k]);
          EXPECT_TRUE(isTraversable(grid, i, policy, true));
          if (k > 0) {
            const Index3 prev = grid.geometry().positionToIndex(r.path_W[k - 1]);
            EXPECT_LE((i - prev).cwiseAbs().maxCoeff(), 1);
          }
        }
      }
  }
  EXPECT_GT(with_path, 20);
  EXPECT_GT(without, 3);
  (void)astar;
}

TEST(GridAStar, GoalInAClosedPocketFailsFast) {
  // Optimistic 2 x 2 x 1 m map, the goal walled into a 3 x 3 x 3 voxel pocket.
  map::OccupancyGrid grid = freeGrid();
  const Index3 g(15, 15, 5);
  for (int dx = -2; dx <= 2; ++dx)
    for (int dy = -2; dy <= 2; ++dy)
      for (int dz = -2; dz <= 2; ++dz)
        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) == 2)
          grid.setState(Index3(g.x() + dx, g.y() + dy, g.z() + dz), map::VoxelState::kOccupied);
  const Vec3 a = centre(grid, Index3(2, 2, 5));
  AStarConfig config;
  config.unknown = UnknownPolicy::kOptimistic;
  config.max_expansions = 3000;
  const PathResult forward = GridAStar(config).search(grid, a, centre(grid, g));
  EXPECT_EQ(forward.status, PathStatus::kBudgetExhausted);
  EXPECT_EQ(forward.expansions, 3000);
  config.goal_pocket_expansions = 100;
  const PathResult checked = GridAStar(config).search(grid, a, centre(grid, g));
  EXPECT_EQ(checked.status, PathStatus::kNoPath);
  EXPECT_EQ(checked.expansions, 27);  // the pocket's cells, each expanded once
  // Outside the pocket the backward search answers nearby goals and hands far ones forward.
  const Vec3 near = centre(grid, Index3(4, 2, 5));
  grid.setState(Index3(3, 1, 4), map::VoxelState::kOccupied);
  for (int y = 0; y < 20; ++y) grid.setState(Index3(3, y, 5), map::VoxelState::kOccupied);
  AStarConfig plain = config;
  plain.goal_pocket_expansions = 0;
  const PathResult a_plain = GridAStar(plain).search(grid, a, near);
  const PathResult a_checked = GridAStar(config).search(grid, a, near);
  ASSERT_TRUE(a_plain.ok());
  ASSERT_TRUE(a_checked.ok());
  EXPECT_NEAR(a_checked.lattice_cost_m, a_plain.lattice_cost_m, 1e-12);
  EXPECT_EQ(a_checked.path_W.front(), a);
  EXPECT_EQ(a_checked.path_W.back(), near);
  AStarConfig negative;
  negative.goal_pocket_expansions = -1;
  EXPECT_THROW(GridAStar{negative}, Error);
}

TEST(GridAStar, UnknownBlockedVersusOptimistic) {
  map::OccupancyGrid grid = freeGrid();
  const Index3 d = grid.geometry().dims();
  for (int y = 0; y < d.y(); ++y)
    for (int z = 0; z < d.z(); ++z) grid.setState(Index3(10, y, z), map::VoxelState::kUnknown);
  AStarConfig blocked;
  AStarConfig optimistic;
  optimistic.unknown = UnknownPolicy::kOptimistic;
  const Vec3 a = centre(grid, Index3(2, 10, 5));
  const Vec3 b = centre(grid, Index3(17, 10, 5));
  EXPECT_EQ(GridAStar(blocked).search(grid, a, b).status, PathStatus::kNoPath);
  const PathResult r = GridAStar(optimistic).search(grid, a, b);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.straight_line);
  EXPECT_NEAR(r.length_m, 1.5, 1e-12);
  EXPECT_EQ(r.path_W.size(), 2u);
}

TEST(GridAStar, ShortcutDetourAndBudget) {
  map::OccupancyGrid grid = freeGrid(0.1);
  // Wall at x = 1.0 m, open at y > 1.6 m; inflation 1 voxel.
  for (int y = 0; y < 16; ++y)
    for (int z = 0; z < 10; ++z) grid.setState(Index3(10, y, z), map::VoxelState::kOccupied);
  const Vec3 a(0.43, 0.52, 0.51), b(1.61, 0.47, 0.49);
  GridAStar astar;
  const PathResult r = astar.search(grid, a, b);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r.straight_line);
  EXPECT_EQ(r.path_W.front(), a);
  EXPECT_EQ(r.path_W.back(), b);
  EXPECT_GT(r.length_m, 2.0);  // around the wall end at y = 1.6 (+ inflation)
  for (std::size_t k = 1; k + 1 < r.path_W.size(); ++k) {
    EXPECT_FALSE(grid.isInflatedOccupied(r.path_W[k]));
  }
  const std::vector<Vec3> shortened = shortenPath(grid, r.path_W);
  EXPECT_LT(shortened.size(), r.path_W.size());
  EXPECT_GE(shortened.size(), 3u);
  EXPECT_EQ(shortened.front(), a);
  EXPECT_EQ(shortened.back(), b);
  for (std::size_t k = 1; k < shortened.size(); ++k) {
    EXPECT_TRUE(
        isSegmentTraversable(grid, shortened[k - 1], shortened[k], UnknownPolicy::kBlocked, true));
    EXPECT_LE((shortened[k] - shortened[k - 1]).norm(), 3.0 + 0.2);
  }
  // Budget: too few expansions for the detour.
  AStarConfig tiny;
  tiny.max_expansions = 10;
  EXPECT_EQ(GridAStar(tiny).search(grid, a, b).status, PathStatus::kBudgetExhausted);
  // The same search object gives the same answer twice (buffers are reset).
  const PathResult again = astar.search(grid, a, b);
  EXPECT_EQ(again.path_W, r.path_W);
}

TEST(GridAStar, CoarseLatticeCrossesADoorWithFewerExpansions) {
  // 2 x 2 x 1 m, a wall at x = 1.0 m with a 0.5 x 0.5 m door: the fine and the 4-voxel lattice
  // both go through the door, the coarse one with far fewer expansions and a similar length.
  map::OccupancyGrid grid = freeGrid();
  for (int y = 0; y < 20; ++y)
    for (int z = 0; z < 10; ++z)
      if (!(y >= 12 && y < 17 && z >= 3 && z < 8))
        grid.setState(Index3(10, y, z), map::VoxelState::kOccupied);
  const Vec3 a(0.25, 0.25, 0.45), b(1.75, 0.35, 0.55);
  AStarConfig fine_config;
  fine_config.straight_line_shortcut = false;
  AStarConfig coarse_config = fine_config;
  coarse_config.lattice_step = 4;
  const PathResult fine = GridAStar(fine_config).search(grid, a, b);
  const PathResult coarse = GridAStar(coarse_config).search(grid, a, b);
  ASSERT_TRUE(fine.ok()) << toString(fine.status);
  ASSERT_TRUE(coarse.ok()) << toString(coarse.status);
  EXPECT_EQ(coarse.path_W.front(), a);
  EXPECT_EQ(coarse.path_W.back(), b);
  EXPECT_LT(coarse.expansions * 5, fine.expansions);
  EXPECT_NEAR(coarse.length_m, fine.length_m, 0.15 * fine.length_m);
  // Every vertex is traversable and one step apart; the last segment runs straight to the goal.
  for (std::size_t k = 1; k < coarse.path_W.size(); ++k) {
    const Index3 i = grid.geometry().positionToIndex(coarse.path_W[k]);
    EXPECT_TRUE(isTraversable(grid, i, UnknownPolicy::kBlocked, true));
    if (k + 1 < coarse.path_W.size()) {
      const Index3 prev = grid.geometry().positionToIndex(coarse.path_W[k - 1]);
      EXPECT_LE((i - prev).cwiseAbs().maxCoeff(), 4);
    }
  }
  const Vec3& last_node = coarse.path_W[coarse.path_W.size() - 2];
  EXPECT_TRUE(isSegmentTraversable(grid, last_node, b, UnknownPolicy::kBlocked, true));
}

/// Random 2 x 2 x 1 m map: mostly free, some occupied and some unknown voxels.
map::OccupancyGrid randomGrid(std::uint64_t seed) {
  map::OccupancyGrid grid = freeGrid();
  Random random(seed);
  const GridGeometry& g = grid.geometry();
  for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
    const double r = random.uniform();
    if (r < 0.12) grid.setState(g.addressToIndex(a), map::VoxelState::kOccupied);
    if (r > 0.9) grid.setState(g.addressToIndex(a), map::VoxelState::kUnknown);
  }
  return grid;
}

void expectSamePath(const PathResult& a, const PathResult& b, int n) {
  ASSERT_EQ(a.status, b.status) << "search " << n;
  ASSERT_EQ(a.expansions, b.expansions) << "search " << n;
  ASSERT_EQ(a.path_W, b.path_W) << "search " << n;
  ASSERT_EQ(a.length_m, b.length_m) << "search " << n;
  ASSERT_EQ(a.lattice_cost_m, b.lattice_cost_m) << "search " << n;
}

class BatchMemory : public ::testing::TestWithParam<int> {};

TEST_P(BatchMemory, GivesTheSameSearchesAsNoMemory) {
  // Differential: a batch remembers each node's traversable neighbours; every search in it must
  // equal the same search by a fresh GridAStar outside any batch, across policies (remembered
  // apart), and a batch after a map change must see the new map.
  map::OccupancyGrid grid = randomGrid(5);
  AStarConfig config;
  config.lattice_step = GetParam();
  config.straight_line_shortcut = false;
  config.unknown = UnknownPolicy::kOptimistic;
  GridAStar batched(config);
  Random random(17);
  const auto randomPoint = [&] {
    return Vec3(random.uniform(0.05, 1.95), random.uniform(0.05, 1.95), random.uniform(0.05, 0.95));
  };
  int found = 0;
  for (int round = 0; round < 3; ++round) {
    batched.beginBatch();
    for (int n = 0; n < 60; ++n) {
      const Vec3 a = randomPoint();
      const Vec3 b = randomPoint();
      const UnknownPolicy policy = n % 5 == 0   ? UnknownPolicy::kBlocked
                                   : n % 5 == 1 ? UnknownPolicy::kClear
                                                : UnknownPolicy::kOptimistic;
      const PathResult expected = GridAStar(config).search(grid, a, b, policy);
      expectSamePath(batched.search(grid, a, b, policy), expected, n);
      found += expected.ok() ? 1 : 0;
    }
    batched.endBatch();
    // Change the map between batches: close a wall across x = 1 m except for a door.
    for (int y = 0; y < 20; ++y)
      for (int z = 0; z < 10; ++z)
        if (!(y >= 4 * round && y < 4 * round + 5))
          grid.setState(Index3(10, y, z), map::VoxelState::kOccupied);
  }
  EXPECT_GT(found, 60);
}

INSTANTIATE_TEST_SUITE_P(Lattices, BatchMemory, ::testing::Values(1, 4));

TEST(GridAStar, CoarseLatticeFallsBackToTheMapLatticeForANarrowGap) {
  // A one-voxel hole at (10, 3, 2): no 4-voxel step from the start's lattice passes it, so the
  // coarse search exhausts its lattice and the map's lattice finds the hole.
  map::OccupancyGrid grid = freeGrid();
  for (int y = 0; y < 20; ++y)
    for (int z = 0; z < 10; ++z)
      if (!(y == 3 && z == 2)) grid.setState(Index3(10, y, z), map::VoxelState::kOccupied);
  AStarConfig c;
  c.straight_line_shortcut = false;
  c.lattice_step = 4;
  const Vec3 a = centre(grid, Index3(1, 1, 1)), b = centre(grid, Index3(18, 17, 8));
  const PathResult r = GridAStar(c).search(grid, a, b);
  ASSERT_TRUE(r.ok()) << toString(r.status);
  bool through_hole = false;
  for (const Vec3& p : r.path_W)
    through_hole |= grid.geometry().positionToIndex(p) == Index3(10, 3, 2);
  EXPECT_TRUE(through_hole);
  // Without the hole neither lattice finds a path.
  grid.setState(Index3(10, 3, 2), map::VoxelState::kOccupied);
  EXPECT_EQ(GridAStar(c).search(grid, a, b).status, PathStatus::kNoPath);
  // The step must be 1..8 voxels.
  for (int bad : {0, 9, -1}) {
    AStarConfig b2;
    b2.lattice_step = bad;
    EXPECT_THROW(GridAStar{b2}, Error) << bad;
  }
}

TEST(GridAStar, BadStartAndGoal) {
  map::OccupancyGrid grid = freeGrid(0.1);
  grid.setState(Index3(5, 5, 5), map::VoxelState::kOccupied);
  GridAStar astar;
  const Vec3 ok(1.55, 1.55, 0.55);
  EXPECT_EQ(astar.search(grid, centre(grid, Index3(5, 5, 5)), ok).status,
            PathStatus::kStartBlocked);
  EXPECT_EQ(astar.search(grid, centre(grid, Index3(6, 5, 5)), ok).status,
            PathStatus::kStartBlocked);  // inflated
  EXPECT_EQ(astar.search(grid, ok, centre(grid, Index3(5, 5, 5))).status, PathStatus::kGoalBlocked);
  EXPECT_EQ(astar.search(grid, ok, Vec3(5, 0, 0)).status, PathStatus::kOutsideMap);
  EXPECT_EQ(astar.search(grid, Vec3(std::nan(""), 0, 0), ok).status, PathStatus::kOutsideMap);
  const PathResult same = astar.search(grid, ok, ok + Vec3(0.01, 0, 0));
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same.path_W.size(), 2u);
  // An all-unknown map: blocked start.
  map::OccupancyGrid empty(map::OccupancyConfig{}, {Vec3(0, 0, 0), Vec3(1, 1, 1)},
                           {Vec3(0, 0, 0), Vec3(1, 1, 1)});
  EXPECT_EQ(astar.search(empty, Vec3(0.2, 0.2, 0.2), Vec3(0.8, 0.8, 0.8)).status,
            PathStatus::kStartBlocked);
  AStarConfig bad;
  bad.heuristic_weight = 0.5;
  EXPECT_THROW(GridAStar{bad}, Error);
  bad = {};
  bad.max_expansions = 0;
  EXPECT_THROW(GridAStar{bad}, Error);
  ShorteningConfig sc;
  sc.max_segment_m = 0;
  const std::vector<Vec3> path{ok, ok};
  EXPECT_THROW(shortenPath(grid, path, sc), Error);
}

TEST(PathShortening, FuelRules) {
  map::OccupancyGrid grid = freeGrid();
  // Straight collinear path of 11 points over 2 m: shortened to [first, midpoint, last].
  std::vector<Vec3> line;
  for (int k = 0; k <= 10; ++k) line.push_back(Vec3(0.05 + 0.18 * k, 1.0, 0.5));
  const std::vector<Vec3> s = shortenPath(grid, line);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_TRUE(s[1].isApprox(0.5 * (line.front() + line.back())));
  // Segments longer than max_segment_m keep intermediate points.
  ShorteningConfig c;
  c.max_segment_m = 0.5;
  const std::vector<Vec3> s2 = shortenPath(grid, line, c);
  EXPECT_GT(s2.size(), 3u);
  for (std::size_t k = 1; k + 1 < s2.size(); ++k)
    EXPECT_LE((s2[k] - s2[k - 1]).norm(), 0.5 + 0.18 + 1e-9);
  EXPECT_TRUE(shortenPath(grid, std::vector<Vec3>{}).empty());
  EXPECT_EQ(shortenPath(grid, std::vector<Vec3>{line[0]}).size(), 1u);
}

}  // namespace
}  // namespace stem::motion

namespace stem::motion {
namespace {

// Issue 14, the ground-contact mechanism of docs/results.md: the ground's top lies in the lower
// part of the voxel layer [0, 0.1) m; grazing rays pass above it through that voxel and end beyond,
// so the layer is mapped FREE and the layer below stays UNKNOWN. No occupied voxel inflates, so
// without a floor prior the planner may fly at z = 0.2-0.3 m with a 0.2 m vehicle radius, within
// 0.2 m of a ground at z = 0.026 m. With the floor prior (and the one-voxel margin) it keeps
// inflationVoxels() = 3 layers, z >= 0.3 m, above the box floor.
TEST(Traversability, GrazedGroundVoxelStillHoldsTheVehicleAboveTheFloor) {
  for (const bool floor_is_solid : {false, true}) {
    map::OccupancyConfig c;
    c.floor_is_solid = floor_is_solid;
    // Map from z = -0.2 m (as the scenes), exploration box from the ground z = 0.
    map::OccupancyGrid grid(c, {Vec3(-1, -1, -0.2), Vec3(1, 1, 1.6)},
                            {Vec3(-1, -1, 0), Vec3(1, 1, 1.5)});
    const GridGeometry& g = grid.geometry();
    for (int x = 0; x < g.dims().x(); ++x)
      for (int y = 0; y < g.dims().y(); ++y)
        for (int z = 0; z < g.dims().z(); ++z) {
          const double zc = g.indexToPosition(Index3(x, y, z)).z();
          // Below the ground unknown; the grazed ground layer and everything above free.
          grid.setState(Index3(x, y, z),
                        zc < 0 ? map::VoxelState::kUnknown : map::VoxelState::kFree);
        }
    const Vec3 low(0.05, 0.05, 0.225);  // the contacts' height in the 200-episode bench
    const Vec3 safe(0.05, 0.05, 0.35);
    EXPECT_EQ(isTraversable(grid, g.positionToIndex(low), UnknownPolicy::kBlocked, true),
              !floor_is_solid)
        << "floor_is_solid = " << floor_is_solid;
    EXPECT_TRUE(isTraversable(grid, g.positionToIndex(safe), UnknownPolicy::kBlocked, true));
    if (floor_is_solid) {
      // The lowest traversable voxel centre keeps more than the radius from any ground surface
      // inside the layer [0, 0.1): 0.35 - 0.1 > 0.2.
      int lowest = -1;
      for (int z = 0; z < g.dims().z() && lowest < 0; ++z)
        if (isTraversable(grid, Index3(10, 10, z), UnknownPolicy::kBlocked, true)) lowest = z;
      ASSERT_GE(lowest, 0);
      EXPECT_GT(g.indexToPosition(Index3(10, 10, lowest)).z() - 0.1, c.inflation_radius_m);
    }
  }
}

// The ceiling contacts of the generalisation bench (fuel-complete, cave-gen seeds 15 and 19:
// vehicle centre at z = 2.40 and 2.60 m under cave rock at the top of a box that ends at z = 2.6
// m): the floor's mechanism mirrored. The rock surface lies in the box's top layer [2.5, 2.6),
// grazed from below and mapped free, the layer above the box unknown, so no occupied voxel holds
// the vehicle off it. With the ceiling prior the highest traversable voxel keeps inflationVoxels()
// = 3 layers below the top of the exploration index box (z = 2.6 m): the vehicle centre stays at
// z <= 2.3 m, the radius + 1 voxel below the box top.
TEST(Traversability, GrazedCeilingVoxelStillHoldsTheVehicleBelowTheBoxTop) {
  for (const bool ceiling_is_solid : {false, true}) {
    map::OccupancyConfig c;
    c.ceiling_is_solid = ceiling_is_solid;
    // cave-gen's vertical extent: map z in [-0.2, 3.4], exploration box z in [0, 2.6].
    map::OccupancyGrid grid(c, {Vec3(-1, -1, -0.2), Vec3(1, 1, 3.4)},
                            {Vec3(-1, -1, 0), Vec3(1, 1, 2.6)});
    const GridGeometry& g = grid.geometry();
    for (int x = 0; x < g.dims().x(); ++x)
      for (int y = 0; y < g.dims().y(); ++y)
        for (int z = 0; z < g.dims().z(); ++z) {
          const double zc = g.indexToPosition(Index3(x, y, z)).z();
          // Everything in the box free (the grazed top layer included), above the box unknown.
          grid.setState(Index3(x, y, z),
                        zc < 0 || zc > 2.6 ? map::VoxelState::kUnknown : map::VoxelState::kFree);
        }
    for (const double z : {2.40, 2.55}) {  // the seed-15 contact height and the top layer
      const Vec3 high(0.05, 0.05, z);
      EXPECT_EQ(isTraversable(grid, g.positionToIndex(high), UnknownPolicy::kBlocked, true),
                !ceiling_is_solid)
          << "z = " << z << ", ceiling_is_solid = " << ceiling_is_solid;
    }
    EXPECT_TRUE(isTraversable(grid, g.positionToIndex(Vec3(0.05, 0.05, 2.25)),
                              UnknownPolicy::kBlocked, true));
    if (ceiling_is_solid) {
      int highest = -1;
      for (int z = g.dims().z() - 1; z >= 0 && highest < 0; --z)
        if (isTraversable(grid, Index3(10, 10, z), UnknownPolicy::kBlocked, true)) highest = z;
      ASSERT_GE(highest, 0);
      // The highest voxel's top face (the highest the vehicle centre gets) keeps the radius + 1
      // voxel below the box top, as at the floor. (The exploration index box ends at 28, not at
      // 29, although (2.6 + 0.2) / 0.1 is 28.000000000000004: GridGeometry::indexBoxOf.)
      const double top_face = g.indexToPosition(Index3(10, 10, highest)).z() + 0.05;
      EXPECT_GE(2.6 - top_face, c.inflation_radius_m + g.resolution() - 1e-9);
      EXPECT_NEAR(top_face, 2.3, 1e-9);
      EXPECT_FALSE(grid.clearOfMapBorder(g.positionToIndex(Vec3(0.05, 0.05, 2.45))));
    }
  }
}

}  // namespace
}  // namespace stem::motion
