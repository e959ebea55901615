#include "stem/planner/travel_time.h"

#include <gtest/gtest.h>

#include <cmath>

#include "stem/core/error.h"
#include "stem/core/random.h"

namespace stem::planner {
namespace {

/// 4 x 4 x 1 m free map with a wall across x = 2 m (open for y > 3 m).
map::OccupancyGrid wallGrid() {
  map::OccupancyConfig c;
  c.inflation_radius_m = 0.1;
  map::OccupancyGrid grid(c, {Vec3(0, 0, 0), Vec3(4, 4, 1)}, {Vec3(0, 0, 0), Vec3(4, 4, 1)});
  const Index3 d = grid.geometry().dims();
  for (int x = 0; x < d.x(); ++x)
    for (int y = 0; y < d.y(); ++y)
      for (int z = 0; z < d.z(); ++z)
        grid.setState(Index3(x, y, z),
                      x == 20 && y < 30 ? map::VoxelState::kOccupied : map::VoxelState::kFree);
  return grid;
}

std::vector<TravelNode> randomNodes(Random& rng, int n, std::int64_t first_id) {
  std::vector<TravelNode> out;
  for (int k = 0; k < n; ++k) {
    Vec3 p(rng.uniform(0.3, 3.7), rng.uniform(0.3, 3.7), rng.uniform(0.3, 0.7));
    if (std::abs(p.x() - 2.05) < 0.3) p.x() += 0.6;
    out.push_back({first_id + k, p, rng.uniform(-kPi, kPi)});
  }
  return out;
}

TEST(TravelTimeMatrix, CostIsMaxOfTranslationAndWrappedYaw) {
  TravelTimeMatrix m;
  EXPECT_DOUBLE_EQ(m.travelTime(1.0, 0.0, 0.0), 2.0);  // 1 m / 0.5 m/s
  EXPECT_DOUBLE_EQ(m.travelTime(0.1, 0.0, 1.4), 2.0);  // 1.4 rad / 0.7 rad/s
  // Wrap-around: 3.0 and -3.0 rad are 2 pi - 6 = 0.283 rad apart, not 6 rad.
  EXPECT_NEAR(m.travelTime(0.0, 3.0, -3.0), (2 * kPi - 6.0) / 0.7, 1e-12);
  EXPECT_NEAR(m.travelTime(0.0, -kPi + 0.1, kPi - 0.1), 0.2 / 0.7, 1e-12);
}

TEST(TravelTimeMatrix, SymmetricLengthsDetoursAndYawWrap) {
  const map::OccupancyGrid grid = wallGrid();
  Random rng(5);
  const std::vector<TravelNode> nodes = randomNodes(rng, 12, 100);
  TravelTimeMatrix m;
  const Pose robot{Vec3(0.5, 0.5, 0.5), 3.1};
  m.update(grid, robot, nodes);
  const route::CostMatrix& c = m.costs();
  ASSERT_EQ(c.size(), 13);
  EXPECT_NO_THROW(c.validate());
  for (int i = 0; i < 13; ++i) {
    EXPECT_EQ(c(i, i), 0.0);
    for (int j = 0; j < 13; ++j) {
      EXPECT_EQ(m.pathLength(i, j), m.pathLength(j, i));
      EXPECT_TRUE(m.reachable(i, j));
      if (i == j) continue;
      const Vec3 pi = i == 0 ? robot.position_W : nodes[i - 1].position_W;
      const Vec3 pj = j == 0 ? robot.position_W : nodes[j - 1].position_W;
      EXPECT_GE(m.pathLength(i, j), (pi - pj).norm() - 1e-9);
      // Crossing the wall needs a detour around its end at y = 3 m.
      if ((pi.x() - 2.05) * (pj.x() - 2.05) < 0 && pi.y() < 2.5 && pj.y() < 2.5) {
        EXPECT_GT(m.pathLength(i, j), (pi - pj).norm() + 0.5);
      }
      const double yi = i == 0 ? robot.yaw_rad : nodes[i - 1].yaw_rad;
      const double yj = j == 0 ? robot.yaw_rad : nodes[j - 1].yaw_rad;
      const double expected = std::max(m.pathLength(i, j) / 0.5, angleDistance(yi, yj) / 0.7);
      EXPECT_NEAR(c(i, j), expected, 1e-12);
      EXPECT_LE(angleDistance(yi, yj), kPi);
    }
  }
  EXPECT_TRUE(c.isSymmetric(1e-12));  // no velocity term: fully symmetric
}

TEST(TravelTimeMatrix, IncrementalRowsAndColumnsEqualFullRecomputation) {
  const map::OccupancyGrid grid = wallGrid();
  Random rng(9);
  std::vector<TravelNode> nodes = randomNodes(rng, 10, 0);
  TravelTimeMatrix incremental;
  Pose robot{Vec3(0.5, 0.5, 0.5), 0.0};
  incremental.update(grid, robot, nodes);
  EXPECT_EQ(incremental.lastComputedPaths(), 10 + 45);
  // Remove three, add four, reorder; robot moves.
  nodes.erase(nodes.begin() + 2, nodes.begin() + 5);
  const std::vector<TravelNode> extra = randomNodes(rng, 4, 50);
  nodes.insert(nodes.begin() + 1, extra.begin(), extra.end());
  std::swap(nodes[0], nodes.back());
  robot.position_W = Vec3(3.2, 3.5, 0.5);
  incremental.update(grid, robot, nodes);
  const int n = static_cast<int>(nodes.size());
  EXPECT_EQ(incremental.lastComputedPaths(), n + (4 * (n - 4) + 6));  // robot row + new pairs
  TravelTimeMatrix full;
  full.update(grid, robot, nodes);
  ASSERT_EQ(incremental.costs().size(), full.costs().size());
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      EXPECT_EQ(incremental.costs()(i, j), full.costs()(i, j)) << i << " " << j;
      EXPECT_EQ(incremental.pathLength(i, j), full.pathLength(i, j));
    }
  incremental.update(grid, robot, nodes);
  EXPECT_EQ(incremental.lastComputedPaths(), n);  // nothing new: robot row only
}

TEST(TravelTimeMatrix, UpdateBudgetPricesTheFarthestPairsAtTheirStraightLineUntilSearched) {
  const map::OccupancyGrid grid = wallGrid();
  Random rng(21);
  const std::vector<TravelNode> nodes = randomNodes(rng, 10, 0);
  const Pose robot{Vec3(0.5, 0.5, 0.5), 0.0};
  TravelTimeConfig unlimited;
  unlimited.astar.straight_line_shortcut = false;  // every pair costs expansions
  TravelTimeMatrix full(unlimited);
  full.update(grid, robot, nodes);
  EXPECT_EQ(full.lastEstimatedPairs(), 0);
  const std::int64_t all_expansions = full.lastExpansions();
  ASSERT_GT(all_expansions, 0);

  TravelTimeConfig budgeted = unlimited;
  budgeted.update_max_expansions = all_expansions / 3;
  TravelTimeMatrix m(budgeted);
  m.update(grid, robot, nodes);
  const int n = 11;
  ASSERT_GT(m.lastEstimatedPairs(), 0);
  // The budget stops the searches at most one search past it.
  EXPECT_LT(m.lastExpansions(), all_expansions);
  double longest_searched = 0.0, shortest_estimated = 1e9;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const Vec3 pi = i == 0 ? robot.position_W : nodes[i - 1].position_W;
      const Vec3 pj = nodes[j - 1].position_W;
      const double straight = (pi - pj).norm();
      if (m.pathLength(i, j) == full.pathLength(i, j)) {
        if (i > 0) longest_searched = std::max(longest_searched, straight);
      } else {
        // Estimated: the straight line, never longer than the searched length.
        EXPECT_NEAR(m.pathLength(i, j), straight, 1e-12) << i << " " << j;
        EXPECT_LE(m.pathLength(i, j), full.pathLength(i, j) + 1e-12);
        EXPECT_TRUE(m.reachable(i, j));
        if (i > 0) shortest_estimated = std::min(shortest_estimated, straight);
      }
    }
  }
  // Viewpoint pairs run nearest first: every searched pair is shorter than every estimated one.
  EXPECT_LT(shortest_estimated, 1e9);
  EXPECT_LE(longest_searched, shortest_estimated);
  // Later updates search the estimated viewpoint pairs until all equal the unlimited matrix; the
  // robot row, recomputed every update within half of the budget, keeps its farthest entries
  // at the straight line.
  for (int k = 0; k < 20; ++k) m.update(grid, robot, nodes);
  int robot_estimated = 0;
  for (int j = 1; j < n; ++j) {
    const double straight = (nodes[j - 1].position_W - robot.position_W).norm();
    if (m.pathLength(0, j) != full.pathLength(0, j)) {
      EXPECT_NEAR(m.pathLength(0, j), straight, 1e-12);
      ++robot_estimated;
    }
  }
  EXPECT_EQ(m.lastEstimatedPairs(), robot_estimated);
  for (int i = 1; i < n; ++i)
    for (int j = 1; j < n; ++j) EXPECT_EQ(m.pathLength(i, j), full.pathLength(i, j)) << i << j;
  // With the robot row's cost within half of the budget, the whole matrix is exact.
  TravelTimeConfig roomy = unlimited;
  roomy.update_max_expansions = 2 * all_expansions + 2;
  TravelTimeMatrix exact(roomy);
  exact.update(grid, robot, nodes);
  EXPECT_EQ(exact.lastEstimatedPairs(), 0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) EXPECT_EQ(exact.pathLength(i, j), full.pathLength(i, j));
  // Same history, same result.
  TravelTimeMatrix again(budgeted);
  again.update(grid, robot, nodes);
  TravelTimeMatrix first(budgeted);
  first.update(grid, robot, nodes);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) EXPECT_EQ(again.pathLength(i, j), first.pathLength(i, j));
  // A negative budget is refused with the field's name.
  TravelTimeConfig bad;
  bad.update_max_expansions = -1;
  try {
    TravelTimeMatrix{bad};
    FAIL() << "accepted a negative budget";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("update_max_expansions"), std::string::npos);
  }
}

TEST(TravelTimeMatrix, FailedSearchesAreRememberedNearWhereTheyRan) {
  const map::OccupancyGrid grid = wallGrid();
  TravelTimeConfig config;
  config.astar.max_expansions = 50;  // far too few for the detour around the wall
  config.astar.goal_pocket_expansions = 0;
  TravelTimeMatrix m(config);
  const std::vector<TravelNode> behind_wall{{1, Vec3(3.5, 0.5, 0.5), 0.0}};
  m.update(grid, Pose{Vec3(0.5, 0.5, 0.5), 0.0}, behind_wall);
  EXPECT_EQ(m.lastComputedPaths(), 1);
  EXPECT_FALSE(m.reachable(0, 1));
  m.update(grid, Pose{Vec3(0.5, 1.2, 0.5), 0.0}, behind_wall);  // moved 0.7 m: not searched
  EXPECT_EQ(m.lastComputedPaths(), 0);
  EXPECT_FALSE(m.reachable(0, 1));
  EXPECT_EQ(m.pathLength(0, 1), config.unreachable_length_m);
  m.update(grid, Pose{Vec3(0.5, 1.6, 0.5), 0.0}, behind_wall);  // 1.1 m from the failure
  EXPECT_EQ(m.lastComputedPaths(), 1);
  // Pairs: a new viewpoint near one that failed to reach viewpoint 1 is not searched against it.
  m.clearCache();
  const Pose near_wall{Vec3(3.5, 1.0, 0.5), 0.0};  // behind the wall, next to viewpoint 1
  std::vector<TravelNode> pair{behind_wall[0], {2, Vec3(0.5, 0.5, 0.5), 0.0}};
  m.update(grid, near_wall, pair);
  // Robot row: 1 reached, 2 fails. Pair (1, 2): viewpoint 1 lies 0.5 m from where the search to
  // 2 failed, so it is priced unreachable without a search.
  EXPECT_EQ(m.lastComputedPaths(), 2);
  EXPECT_FALSE(m.reachable(0, 2));
  EXPECT_FALSE(m.reachable(1, 2));
  pair.push_back({3, Vec3(0.5, 0.9, 0.5), 0.0});  // 0.4 m from viewpoint 2
  m.update(grid, near_wall, pair);
  // Robot row: 1 and 3 searched (3 fails), 2 remembered; pairs: (1, 2) cached, (1, 3) remembered
  // (viewpoint 1 is near the robot's failed search to 3), (2, 3) searched.
  EXPECT_EQ(m.lastComputedPaths(), 3);
  EXPECT_FALSE(m.reachable(1, 3));
  EXPECT_TRUE(m.reachable(2, 3));
  // A blocked start (inside the wall's inflation) is not remembered as a failure of the viewpoint.
  m.clearCache();
  m.update(grid, Pose{Vec3(1.95, 0.5, 0.5), 0.0}, behind_wall);
  EXPECT_EQ(m.lastComputedPaths(), 1);
  m.update(grid, Pose{Vec3(1.5, 0.5, 0.5), 0.0}, behind_wall);
  EXPECT_EQ(m.lastComputedPaths(), 1);
  // retry_unreachable_after_m = 0 searches on every update; a negative value is rejected.
  config.retry_unreachable_after_m = 0.0;
  TravelTimeMatrix always(config);
  always.update(grid, Pose{Vec3(0.5, 0.5, 0.5), 0.0}, behind_wall);
  always.update(grid, Pose{Vec3(0.5, 0.5, 0.5), 0.0}, behind_wall);
  EXPECT_EQ(always.lastComputedPaths(), 1);
  config.retry_unreachable_after_m = -1.0;
  EXPECT_THROW(TravelTimeMatrix{config}, Error);
}

TEST(TravelTimeMatrix, VelocityTermUnreachableAndBadInput) {
  map::OccupancyGrid grid = wallGrid();
  TravelTimeConfig config;
  config.velocity_direction_term = true;
  TravelTimeMatrix m(config);
  const Pose robot{Vec3(0.5, 0.5, 0.5), 0.0};
  std::vector<TravelNode> nodes{{1, Vec3(1.5, 0.5, 0.5), 0.0}, {2, Vec3(0.5, 1.5, 0.5), 0.0}};
  m.update(grid, robot, nodes, Vec3(1.0, 0.0, 0.0));
  EXPECT_NEAR(m.costs()(0, 1), 2.0, 1e-9);                  // along the velocity
  EXPECT_NEAR(m.costs()(0, 2), 2.0 + 1.5 * kPi / 2, 1e-9);  // 90 deg off the velocity
  EXPECT_NEAR(m.costs()(2, 0), 2.0, 1e-9);                  // no term towards the robot
  // A viewpoint inside the wall is unreachable.
  nodes.push_back({3, Vec3(2.05, 1.0, 0.5), 0.0});
  m.update(grid, robot, nodes);
  EXPECT_FALSE(m.reachable(0, 3));
  EXPECT_EQ(m.pathLength(1, 3), config.unreachable_length_m);
  EXPECT_NEAR(m.costs()(1, 3), 1000.0 / 0.5, 1e-9);
  EXPECT_NO_THROW(m.costs().validate());
  // Empty viewpoint list: 1 x 1 matrix.
  m.update(grid, robot, {});
  EXPECT_EQ(m.costs().size(), 1);
  // Bad input.
  TravelTimeConfig bad;
  bad.limits.max_speed_m_s = 0;
  EXPECT_THROW(TravelTimeMatrix{bad}, Error);
  bad = {};
  bad.limits.max_yaw_rate_rad_s = 0;
  EXPECT_THROW(TravelTimeMatrix{bad}, Error);
  std::vector<TravelNode> dup{{7, Vec3(1, 1, 0.5), 0}, {7, Vec3(1, 2, 0.5), 0}};
  EXPECT_THROW(m.update(grid, robot, dup), Error);
  std::vector<TravelNode> nan{{7, Vec3(std::nan(""), 1, 0.5), 0}};
  EXPECT_THROW(m.update(grid, robot, nan), Error);
  EXPECT_THROW(m.pathLength(0, 5), Error);
}

}  // namespace
}  // namespace stem::planner
