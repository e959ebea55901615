#include "stem/planner/path_planning.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

namespace stem::planner {
namespace {

using motion::UnknownPolicy;

// The generalisation contact of issue 14 (fuel-complete, cave-gen:8): the vehicle flew along
// known-free space beside rock its camera had never seen. Only occupied voxels inflate, so a
// path that merely avoids unknown voxels can pass within the vehicle radius of a surface hidden
// in them. Here: a 4 x 2 m room, all known free except an unseen region y >= 1.1 m in
// x in [1.5, 2.5] m, whose rock surface is at y = 1.12 m; start and goal at y = 1.0 m.
constexpr double kUnknownFromY = 1.1;
constexpr double kHiddenSurfaceY = 1.12;

map::OccupancyGrid roomWithUnseenPocket() {
  map::OccupancyGrid grid(map::OccupancyConfig{}, {Vec3(0, 0, -0.2), Vec3(4, 2, 1.8)},
                          {Vec3(0, 0, 0), Vec3(4, 2, 1.6)});
  const GridGeometry& g = grid.geometry();
  for (int x = 0; x < g.dims().x(); ++x)
    for (int y = 0; y < g.dims().y(); ++y)
      for (int z = 0; z < g.dims().z(); ++z) {
        const Vec3 p = g.indexToPosition(Index3(x, y, z));
        const bool unseen = p.x() > 1.5 && p.x() < 2.5 && p.y() > kUnknownFromY;
        grid.setState(Index3(x, y, z), unseen ? map::VoxelState::kUnknown : map::VoxelState::kFree);
      }
  return grid;
}

/// Smallest distance [m] of the polyline start -> waypoints from the plane y = surface_y, over
/// the x range of the pocket, sampled every 1 cm.
double closestApproach(const Vec3& start, const std::vector<Vec3>& waypoints, double surface_y) {
  double closest = std::numeric_limits<double>::infinity();
  Vec3 previous = start;
  for (const Vec3& next : waypoints) {
    const int steps = std::max(1, static_cast<int>((next - previous).norm() / 0.01));
    for (int s = 0; s <= steps; ++s) {
      const Vec3 p = previous + (next - previous) * (static_cast<double>(s) / steps);
      if (p.x() > 1.5 && p.x() < 2.5) closest = std::min(closest, surface_y - p.y());
    }
    previous = next;
  }
  return closest;
}

TEST(ExecutablePath, KeepsTheVehicleRadiusFromUnknownSpaceWherePossible) {
  const map::OccupancyGrid grid = roomWithUnseenPocket();
  motion::GridAStar astar;
  const Vec3 start(0.45, 1.0, 0.8), goal(3.55, 1.0, 0.8);
  const double radius = grid.config().inflation_radius_m;

  PathSearchConfig blocked_only;
  blocked_only.clear_of_unknown = false;
  const std::optional<ExecutablePath> old_rule =
      executablePath(grid, astar, start, goal, blocked_only);
  ASSERT_TRUE(old_rule);
  EXPECT_EQ(old_rule->unknown, UnknownPolicy::kBlocked);
  // Unknown space only blocked: the straight line, 0.12 m from the hidden surface (a contact).
  EXPECT_LT(closestApproach(start, old_rule->waypoints_W, kHiddenSurfaceY), radius);

  const std::optional<ExecutablePath> clear =
      executablePath(grid, astar, start, goal, PathSearchConfig{});
  ASSERT_TRUE(clear);
  EXPECT_EQ(clear->unknown, UnknownPolicy::kClear);
  EXPECT_NEAR((clear->waypoints_W.back() - goal).norm(), 0.0, 1e-12);
  // Clear of unknown space by the radius, so of any surface hidden in it.
  EXPECT_GE(closestApproach(start, clear->waypoints_W, kUnknownFromY), radius - 1e-9);
  EXPECT_GE(closestApproach(start, clear->waypoints_W, kHiddenSurfaceY), radius);
  Vec3 previous = start;
  for (const Vec3& p : clear->waypoints_W) {
    EXPECT_TRUE(isExecutableSegment(grid, previous, p, UnknownPolicy::kClear));
    previous = p;
  }
}

TEST(ExecutablePath, FallsBackToBlockingUnknownWhenNoClearPathExists) {
  const map::OccupancyGrid grid = roomWithUnseenPocket();
  motion::GridAStar astar;
  // A goal beside the unseen pocket: no path can keep the radius from unknown space at its end,
  // so the path only avoids unknown space (as before the clearance), rather than none at all.
  const Vec3 start(0.45, 1.0, 0.8), goal(2.0, 1.0, 0.8);
  const std::optional<ExecutablePath> path =
      executablePath(grid, astar, start, goal, PathSearchConfig{});
  ASSERT_TRUE(path);
  EXPECT_EQ(path->unknown, UnknownPolicy::kBlocked);
  EXPECT_NEAR((path->waypoints_W.back() - goal).norm(), 0.0, 1e-12);
  EXPECT_FALSE(isExecutableSegment(grid, goal, goal, UnknownPolicy::kClear));
  EXPECT_TRUE(isExecutableSegment(grid, goal, goal, UnknownPolicy::kBlocked));
}

TEST(ExecutablePath, ACoarseLatticeReachesAGoalBeyondTheBudgetOfTheMapLattice) {
  // A known-free 20 x 4 m hall: with 500 expansions the map's lattice does not reach the far end
  // (more than 200 voxels away, around a wall); the fallback lattice (step 4, every voxel of a step
  // traversable) does, and its path is executable under the same rule.
  map::OccupancyGrid grid(map::OccupancyConfig{}, {Vec3(0, 0, -0.2), Vec3(20, 4, 1.8)},
                          {Vec3(0, 0, 0), Vec3(20, 4, 1.6)});
  const GridGeometry& g = grid.geometry();
  for (int x = 0; x < g.dims().x(); ++x)
    for (int y = 0; y < g.dims().y(); ++y)
      for (int z = 0; z < g.dims().z(); ++z) grid.setState(Index3(x, y, z), map::VoxelState::kFree);
  // A wall across the middle (x = 10 m) with a 2 m gap at y > 2 m: no straight segment.
  for (int y = 0; y < 20; ++y)
    for (int z = 0; z < g.dims().z(); ++z)
      grid.setState(Index3(100, y, z), map::VoxelState::kOccupied);
  motion::AStarConfig small;
  small.unknown = UnknownPolicy::kBlocked;
  small.max_expansions = 500;
  motion::GridAStar astar(small);
  small.lattice_step = 4;
  motion::GridAStar coarse(small);
  const Vec3 start(0.55, 1.05, 0.85), goal(19.45, 0.95, 0.75);
  PathSearchConfig config;
  config.max_plan_length_m = 100.0;  // the whole path, to check it reaches the goal
  EXPECT_FALSE(executablePath(grid, astar, start, goal, config));
  const std::optional<ExecutablePath> path =
      executablePath(grid, astar, start, goal, config, &coarse);
  ASSERT_TRUE(path);
  EXPECT_NEAR((path->waypoints_W.back() - goal).norm(), 0.0, 1e-12);
  Vec3 previous = start;
  for (const Vec3& p : path->waypoints_W) {
    EXPECT_TRUE(isExecutableSegment(grid, previous, p, path->unknown));
    previous = p;
  }
}

}  // namespace
}  // namespace stem::planner
