// The revealed unknown volume of a viewpoint and the expected-time route weights built from it.

#include "stem/gain/expected_time.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "stem/core/error.h"
#include "stem/gain/revealed_volume.h"
#include "stem/map/occupancy_grid.h"

namespace stem::gain {
namespace {

const AlignedBox kMap{Vec3(-6, -6, -3), Vec3(6, 6, 3)};

/// A 2 m cube, every voxel known free.
map::OccupancyGrid knownFreeGrid() {
  const AlignedBox small{Vec3(-1, -1, -1), Vec3(1, 1, 1)};
  map::OccupancyGrid grid(map::OccupancyConfig{}, small, small);
  const IndexBox all = grid.explorationIndexBox();
  for (int x = all.min.x(); x < all.max.x(); ++x) {
    for (int y = all.min.y(); y < all.max.y(); ++y) {
      for (int z = all.min.z(); z < all.max.z(); ++z) {
        grid.setState(Index3(x, y, z), map::VoxelState::kFree);
      }
    }
  }
  return grid;
}

/// Volume of the level camera's angular rectangle between ranges r0 and r1 [m^3].
double frustumVolume(const CameraIntrinsics& camera, double r0, double r1) {
  return 2.0 * camera.halfFovX() * 2.0 * std::sin(camera.halfFovY()) *
         (r1 * r1 * r1 - r0 * r0 * r0) / 3.0;
}

TEST(RevealedUnknownVolume, IsTheFrustumVolumeInUnknownSpaceAndStopsAtObstacles) {
  map::OccupancyGrid grid(map::OccupancyConfig{}, kMap, kMap);
  const CameraIntrinsics camera;
  const Vec3 p(0.05, 0.05, 0.05);
  const double full = revealedUnknownVolume(grid, camera, p, 0.0);
  const double expected = frustumVolume(camera, camera.min_range_m, camera.max_range_m);
  EXPECT_NEAR(full, expected, 0.02 * expected);
  // The same in any direction.
  EXPECT_NEAR(revealedUnknownVolume(grid, camera, p, 2.0), full, 0.02 * full);

  // A wall 1 m ahead: rays stop at it, so the volume lies between the frustum's up to 1 m and up
  // to the wall's farthest point seen (1 m / (cos(hfov_x) cos(hfov_y)) < 2 m).
  for (int y = -60; y < 60; ++y) {
    for (int z = -30; z < 30; ++z)
      grid.setState(Index3(70, y + 60, z + 30), map::VoxelState::kOccupied);
  }
  const double walled = revealedUnknownVolume(grid, camera, p, 0.0);
  EXPECT_GT(walled, 0.98 * frustumVolume(camera, camera.min_range_m, 0.95));
  EXPECT_LT(walled, frustumVolume(camera, camera.min_range_m, 2.0));
  // Looking away from the wall sees the whole frustum again.
  EXPECT_NEAR(revealedUnknownVolume(grid, camera, p, kPi), full, 0.02 * full);
}

TEST(RevealedUnknownVolume, KnownFreeSpaceRevealsNothingAndBadPosesAreErrors) {
  map::OccupancyGrid grid = knownFreeGrid();
  EXPECT_DOUBLE_EQ(revealedUnknownVolume(grid, CameraIntrinsics{}, Vec3::Zero(), 0.0), 0.0);
  EXPECT_DOUBLE_EQ(unknownVolume(grid), 0.0);
  try {
    revealedUnknownVolume(grid, CameraIntrinsics{},
                          Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0), 0.0);
    ADD_FAILURE() << "accepted a NaN viewpoint";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("revealedUnknownVolume"), std::string::npos);
  }
  RevealedVolumeConfig rays;
  rays.azimuth_rays = 0;
  EXPECT_THROW(revealedUnknownVolume(grid, CameraIntrinsics{}, Vec3::Zero(), 0.0, rays), Error);
}

TEST(ExpectedTimeWeights, NodesAndTheRouteEndShareOneBelief) {
  map::OccupancyGrid grid(map::OccupancyConfig{}, kMap, kMap);
  const CameraIntrinsics camera;
  const double unknown = unknownVolume(grid);
  EXPECT_NEAR(unknown, 12.0 * 12.0 * 6.0, 1e-6);
  PlannerNode near_clue;
  near_clue.position_W = Vec3(0.05, 0.05, 0.05);
  near_clue.clue_share = 0.3;
  PlannerNode plain;
  plain.position_W = Vec3(-3.05, 2.05, 0.05);
  plain.yaw_rad = 1.0;
  const std::vector<PlannerNode> nodes{near_clue, plain};
  const double m = 0.4;
  const ExpectedTimeWeights w = expectedTimeWeights(grid, camera, nodes, m);
  ASSERT_EQ(w.weights.size(), 2u);
  const double u0 = revealedUnknownVolume(grid, camera, near_clue.position_W, 0.0);
  const double u1 = revealedUnknownVolume(grid, camera, plain.position_W, 1.0);
  EXPECT_DOUBLE_EQ(w.unknown_m3, unknown);
  EXPECT_NEAR(w.weights[0], (1 - m) * u0 / unknown + 0.3, 1e-12);
  EXPECT_NEAR(w.weights[1], (1 - m) * u1 / unknown, 1e-12);
  // What no node reveals: the rest of the uniform part and the clue mass on no node (0.1).
  EXPECT_NEAR(w.end_weight, (1 - m) * (unknown - u0 - u1) / unknown + 0.1, 1e-12);
  EXPECT_NEAR(w.weights[0] + w.weights[1] + w.end_weight, 1.0, 1e-12);
  // Much unknown space left: the end of the route weighs more than any node (coverage first).
  EXPECT_GT(w.end_weight, w.weights[0]);

  EXPECT_THROW(expectedTimeWeights(grid, camera, nodes, 1.5), Error);
  EXPECT_THROW(expectedTimeWeights(grid, camera, nodes, std::numeric_limits<double>::quiet_NaN()),
               Error);
}

TEST(ExpectedTimeWeights, NothingLeftToFindFallsBackToTheShortestPath) {
  map::OccupancyGrid grid = knownFreeGrid();
  const std::vector<PlannerNode> nodes(3);
  const ExpectedTimeWeights w = expectedTimeWeights(grid, CameraIntrinsics{}, nodes, 0.0);
  for (const double x : w.weights) EXPECT_DOUBLE_EQ(x, 0.0);
  EXPECT_DOUBLE_EQ(w.end_weight, 1.0);
}

}  // namespace
}  // namespace stem::gain
