// Depth integration against an exact analytic scene (tests/map/analytic_scene.h).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>
#include <vector>

#include "map/analytic_scene.h"
#include "stem/core/error.h"
#include "stem/map/occupancy_grid.h"

namespace stem {
namespace {

using test::AnalyticScene;
using test::levelCamera;

using IndexSet = std::set<std::tuple<int, int, int>>;
std::tuple<int, int, int> key(const Index3& i) { return {i.x(), i.y(), i.z()}; }

const AlignedBox kMap{Vec3(-3, -3, -0.5), Vec3(3, 3, 3)};
const AlignedBox kExplore{Vec3(-2, -2, 0), Vec3(2, 2, 2.5)};

/// A room whose walls lie in the middle of voxels (no boundary ambiguity) with a pillar.
AnalyticScene boxRoom() {
  AnalyticScene scene;
  scene.room = AlignedBox{Vec3(-1.95, -1.95, 0.05), Vec3(1.95, 1.95, 2.45)};
  scene.solids.push_back(AlignedBox{Vec3(0.85, 0.45, 0.05), Vec3(1.25, 0.85, 1.55)});
  return scene;
}

struct Expected {
  IndexSet occupied;    ///< voxels of unambiguous hit points
  IndexSet may_occupy;  ///< both voxels of hit points within 1e-6 of a voxel face
  std::vector<std::pair<Vec3, Vec3>> free_segments;  ///< camera -> 0.25 m before the end (world)
};

/// Independent expectation from the scene: same sampling rule as documented in integrateDepth.
Expected expectedVoxels(const AnalyticScene& scene, const CameraIntrinsics& intrinsics,
                        const Transform& T_W_C, const map::OccupancyConfig& config,
                        const GridGeometry& geometry) {
  Expected e;
  const Vec3 o = T_W_C.translation();
  for (int v = config.border_margin_px; v < intrinsics.height - config.border_margin_px;
       v += config.pixel_skip) {
    for (int u = config.border_margin_px; u < intrinsics.width - config.border_margin_px;
         u += config.pixel_skip) {
      const Vec3 dir = T_W_C.linear() * intrinsics.pixelRay(u, v);
      const double t = scene.intersect(o, dir);
      const double range =
          std::isfinite(t) ? t * dir.norm() : std::numeric_limits<double>::infinity();
      const double length = std::min(range, config.max_ray_length_m);
      const Vec3 unit = dir.normalized();
      if (range <= config.max_ray_length_m) {
        const Vec3 p = o + dir * t;
        const Vec3 g = (p - geometry.origin()) / geometry.resolution();
        const Vec3 frac = g.array() - g.array().round();
        if ((frac.array().abs() < 1e-6).any()) {
          for (const Vec3& q : {Vec3(p - unit * 1e-5), Vec3(p + unit * 1e-5)}) {
            e.may_occupy.insert(key(geometry.positionToIndex(q)));
          }
          e.may_occupy.insert(key(geometry.positionToIndex(p)));
        } else {
          e.occupied.insert(key(geometry.positionToIndex(p)));
        }
      }
      if (length > 0.3) e.free_segments.emplace_back(o, o + unit * (length - 0.25));
    }
  }
  return e;
}

void checkBoxRoom(bool deduplicate_rays) {
  map::OccupancyConfig config;
  config.deduplicate_rays = deduplicate_rays;
  map::OccupancyGrid grid(config, kMap, kExplore);
  const GridGeometry& g = grid.geometry();
  const CameraIntrinsics intrinsics;
  const AnalyticScene scene = boxRoom();
  const Transform T_W_C = levelCamera(Vec3(-0.95, -0.45, 1.05), 0.1);
  const DepthImage depth = scene.render(intrinsics, T_W_C);
  const IndexBox update = grid.integrateDepth(depth, intrinsics, T_W_C);
  const Expected e = expectedVoxels(scene, intrinsics, T_W_C, config, g);
  ASSERT_GT(e.occupied.size(), 500u);

  // Occupied voxels: exactly the hit voxels (ambiguous face hits may go either way).
  IndexSet occupied;
  IndexBox known_box;
  for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
    if (grid.isUnknownAt(a)) continue;
    known_box.extend(g.addressToIndex(a));
    if (grid.isOccupiedAt(a)) occupied.insert(key(g.addressToIndex(a)));
  }
  for (const auto& k : e.occupied) {
    EXPECT_TRUE(occupied.count(k))
        << std::get<0>(k) << " " << std::get<1>(k) << " " << std::get<2>(k);
  }
  for (const auto& k : occupied) EXPECT_TRUE(e.occupied.count(k) || e.may_occupy.count(k));

  // Free space along every ray up to 0.25 m before its end (unless another ray's hit is there).
  int free_checked = 0;
  int unknown_on_free_segment = 0;
  for (const auto& [a, b] : e.free_segments) {
    for (double s = 0.0; s <= 1.0; s += 0.05) {
      const Index3 i = g.positionToIndex(a + s * (b - a));
      const map::VoxelState st = grid.state(i);
      if (st == map::VoxelState::kOccupied) {
        EXPECT_TRUE(e.occupied.count(key(i)) || e.may_occupy.count(key(i)));
      } else {
        if (deduplicate_rays && st == map::VoxelState::kUnknown) {
          ++unknown_on_free_segment;  // crossed only by de-duplicated rays (documented)
          continue;
        }
        ASSERT_EQ(st, map::VoxelState::kFree) << i.transpose();
        ++free_checked;
      }
    }
  }
  EXPECT_GT(free_checked, 100000);
  EXPECT_LT(unknown_on_free_segment, free_checked / 1000) << "de-duplication lost too much";

  // Unknown: behind the walls, behind the pillar's hidden side, behind the camera.
  EXPECT_TRUE(grid.isUnknown(Vec3(2.35, 0.0, 1.0)));
  EXPECT_TRUE(grid.isUnknown(Vec3(1.5, 0.9, 1.0)));  // shadow of the pillar seen from the camera
  EXPECT_TRUE(grid.isUnknown(Vec3(-1.6, -0.45, 1.05)));
  EXPECT_TRUE(grid.isUnknown(Vec3(0.0, 0.0, -0.25)));  // below the floor

  // The update box is the tight bounding box of the touched voxels.
  EXPECT_EQ(update.min, known_box.min);
  EXPECT_EQ(update.max, known_box.max);
  const map::IntegrationStats& stats = grid.lastIntegrationStats();
  EXPECT_EQ(stats.pixels_used, ((480 - 4 + 3) / 4) * ((848 - 4 + 3) / 4));
  // Every touched voxel lies in the exploration box in this scene.
  EXPECT_EQ(stats.voxels_updated, grid.explorationCounts().known);
  EXPECT_GT(stats.rays_cast, 0);
  EXPECT_LE(stats.rays_cast, stats.pixels_used);
  if (!deduplicate_rays) {
    EXPECT_EQ(stats.rays_cast, stats.pixels_used);
  }
}

TEST(DepthIntegration, BoxRoomGivesExpectedFreeOccupiedUnknown) { checkBoxRoom(false); }
TEST(DepthIntegration, BoxRoomWithRayDeduplication) { checkBoxRoom(true); }

TEST(DepthIntegration, OneUpdatePerVoxelPerFrameHitsWin) {
  const map::OccupancyConfig config;
  map::OccupancyGrid grid(config, kMap, kExplore);
  const CameraIntrinsics intrinsics;
  const AnalyticScene scene = boxRoom();
  const Transform T_W_C = levelCamera(Vec3(-0.95, -0.45, 1.05), 0.1);
  grid.integrateDepth(scene.render(intrinsics, T_W_C), intrinsics, T_W_C);
  const float after_hit =
      std::min(config.logOddsOccupied() + config.logOddsHit(), config.logOddsMax());
  const float after_miss = config.logOddsOccupied() + config.logOddsMiss();
  const GridGeometry& g = grid.geometry();
  int hits = 0;
  for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
    if (grid.isUnknownAt(a)) continue;
    // Voxels crossed by hundreds of rays still received exactly one update.
    if (grid.isOccupiedAt(a)) {
      ++hits;
      ASSERT_EQ(grid.logOddsAt(a), after_hit);
    } else {
      ASSERT_EQ(grid.logOddsAt(a), after_miss);
    }
  }
  EXPECT_EQ(hits, grid.lastIntegrationStats().hit_voxels);
  // The camera voxel (crossed by every ray) is free with a single miss.
  EXPECT_EQ(grid.logOddsAt(g.indexToAddress(g.positionToIndex(T_W_C.translation()))), after_miss);
}

TEST(DepthIntegration, HitWinsOverMissInTheSameVoxel) {
  // Two pixels: one ends in voxel V as a hit, the other passes through V to a farther surface.
  map::OccupancyConfig config;
  config.pixel_skip = 1;
  config.border_margin_px = 0;
  map::OccupancyGrid grid(config, kMap, kExplore);
  CameraIntrinsics intrinsics;
  intrinsics.width = 2;
  intrinsics.height = 1;
  intrinsics.fx = intrinsics.fy = 100.0;
  intrinsics.cx = 0.0;  // pixel 0 looks straight ahead, pixel 1 at a small angle
  intrinsics.cy = 0.0;
  const Transform T_W_C = levelCamera(Vec3(0.05, 0.05, 1.05), 0.0);
  DepthImage depth(2, 1);
  depth.at(0, 0) = 1.0f;  // hit at x = 1.05 (voxel centre)
  depth.at(1, 0) = 2.0f;  // ray (0.01, 0, 1) * 2: crosses x = 1.05 at y offset 0.0105 -> same voxel
  grid.integrateDepth(depth, intrinsics, T_W_C);
  EXPECT_TRUE(grid.isOccupied(Vec3(1.05, 0.05, 1.05)));
  EXPECT_TRUE(grid.isOccupied(Vec3(2.05, 0.05 - 0.02, 1.05)));
  EXPECT_TRUE(grid.isFree(Vec3(0.55, 0.05, 1.05)));
  // Same with the pixel order reversed (the miss is registered first).
  map::OccupancyGrid grid2(config, kMap, kExplore);
  DepthImage swapped(2, 1);
  intrinsics.cx = 1.0;  // now pixel 1 looks straight ahead and pixel 0 at the small angle
  swapped.at(1, 0) = 1.0f;
  swapped.at(0, 0) = 2.0f;
  grid2.integrateDepth(swapped, intrinsics, T_W_C);
  EXPECT_TRUE(grid2.isOccupied(Vec3(1.05, 0.05, 1.05)));
}

/// One-pixel camera looking along +x from `x0`: a ray ending at depth d.
struct PixelProbe {
  map::OccupancyGrid grid;
  CameraIntrinsics intrinsics;
  Transform T_W_C = levelCamera(Vec3(-2.45, 0.05, 1.05), 0.0);
  explicit PixelProbe(const map::OccupancyConfig& config) : grid(config, kMap, kMap) {
    intrinsics.width = 1;
    intrinsics.height = 1;
    intrinsics.fx = intrinsics.fy = 100.0;
    intrinsics.cx = intrinsics.cy = 0.0;
  }
  void shoot(float d) {
    DepthImage depth(1, 1, d);
    grid.integrateDepth(depth, intrinsics, T_W_C);
  }
};

map::OccupancyConfig probeConfig() {
  map::OccupancyConfig c;
  c.pixel_skip = 1;
  c.border_margin_px = 0;
  return c;
}

TEST(DepthIntegration, LogOddsClampingAndThresholdsWithoutFirstTouchRule) {
  map::OccupancyConfig config = probeConfig();
  config.first_update_from_occupancy_threshold = false;  // plain log-odds from 0
  PixelProbe probe(config);
  const Vec3 target(-0.45, 0.05, 1.05);  // 2.0 m ahead
  const VoxelAddress a =
      probe.grid.geometry().indexToAddress(probe.grid.geometry().positionToIndex(target));
  const float h = config.logOddsHit();
  const float m = config.logOddsMiss();
  probe.shoot(2.0f);
  EXPECT_FLOAT_EQ(probe.grid.logOddsAt(a), h);
  EXPECT_TRUE(probe.grid.isFreeAt(a));  // 0.62 < logit(0.8): not yet occupied
  probe.shoot(2.0f);
  EXPECT_FALSE(probe.grid.isOccupiedAt(a));  // 1.24
  probe.shoot(2.0f);
  EXPECT_TRUE(probe.grid.isOccupiedAt(a));  // 1.86 > 1.386
  probe.shoot(2.0f);
  EXPECT_FLOAT_EQ(probe.grid.logOddsAt(a), config.logOddsMax());  // clamped at logit(0.9)
  for (int k = 0; k < 5; ++k) probe.shoot(2.0f);
  EXPECT_FLOAT_EQ(probe.grid.logOddsAt(a), config.logOddsMax());
  probe.shoot(2.5f);  // now the voxel is passed through: one miss
  EXPECT_FLOAT_EQ(probe.grid.logOddsAt(a), config.logOddsMax() + m);
  EXPECT_TRUE(probe.grid.isOccupiedAt(a));  // 1.58 > 1.386
  probe.shoot(2.5f);
  EXPECT_TRUE(probe.grid.isFreeAt(a));
  for (int k = 0; k < 10; ++k) probe.shoot(2.5f);
  EXPECT_FLOAT_EQ(probe.grid.logOddsAt(a), config.logOddsMin());  // clamped, still known
  EXPECT_TRUE(probe.grid.isFreeAt(a));
  EXPECT_EQ(probe.grid.explorationCounts().occupied, 1);  // the voxel at 2.5 m
}

TEST(DepthIntegration, StemOriginalPresetMakesObstaclesSticky) {
  // stem_original.md 1.4: with p_miss 0.48 and p_max 0.99 an occupied voxel needs 47 misses.
  map::OccupancyConfig config = map::OccupancyConfig::stemOriginal();
  config.pixel_skip = 1;
  config.border_margin_px = 0;
  PixelProbe probe(config);
  const Vec3 target(-0.45, 0.05, 1.05);
  for (int k = 0; k < 10; ++k) probe.shoot(2.0f);
  EXPECT_FLOAT_EQ(probe.grid.logOddsAt(probe.grid.geometry().indexToAddress(
                      probe.grid.geometry().positionToIndex(target))),
                  config.logOddsMax());
  for (int k = 0; k < 46; ++k) probe.shoot(2.5f);
  EXPECT_TRUE(probe.grid.isOccupied(target));
  probe.shoot(2.5f);
  EXPECT_TRUE(probe.grid.isFree(target));
}

// The wall contact of issue 14 (fuel-complete, Earthquake trial 5): wall_1 is 2.8 cm thick and
// straddles a voxel boundary. Seen head-on, its voxel is occupied; rays running along the wall a
// few centimetres off it (the vehicle flying beside it) pass through that voxel without touching
// the wall and clear it. The state follows the rays; with remember_obstacles the inflation of a
// confirmed obstacle (hit in two frames; what paths and the collision check avoid) stays.
TEST(DepthIntegration, GrazingRaysClearAThinWallButNotItsInflation) {
  AnalyticScene scene;
  scene.solids.push_back(AlignedBox{Vec3(0.986, -1.0, 0.05), Vec3(1.014, 1.0, 2.0)});
  const Vec3 wall_voxel(0.95, 0.05, 1.05);  // [0.9, 1.0): the wall fills its last 1.4 cm
  const Vec3 approach(0.75, 0.05, 1.05);    // where a vehicle flying at the wall would be
  for (const bool remember : {false, true}) {
    map::OccupancyConfig config = probeConfig();
    config.remember_obstacles = remember;
    PixelProbe probe(config);
    probe.T_W_C = levelCamera(Vec3(-0.45, 0.05, 1.05), 0.0);  // head-on, 1.44 m away
    for (int frame = 0; frame < 2; ++frame) {                 // two frames: a confirmed obstacle
      probe.grid.integrateDepth(scene.render(probe.intrinsics, probe.T_W_C), probe.intrinsics,
                                probe.T_W_C);
    }
    ASSERT_TRUE(probe.grid.isOccupied(wall_voxel));
    ASSERT_TRUE(probe.grid.isInflatedOccupied(approach));
    // Along +y at x = 0.95 m, 3.6 cm off the wall face: the ray never meets the wall and ends
    // beyond the maximum ray length (a far surface).
    probe.T_W_C = levelCamera(Vec3(0.95, -1.45, 1.05), kPi / 2);
    const Vec3 ray_W = probe.T_W_C.linear() * probe.intrinsics.pixelRay(0, 0);
    ASSERT_FALSE(std::isfinite(scene.intersect(probe.T_W_C.translation(), ray_W)));
    for (int frame = 0; frame < 2; ++frame) probe.shoot(5.0f);
    EXPECT_TRUE(probe.grid.isFree(wall_voxel)) << "the grazing mechanism is not reproduced";
    EXPECT_EQ(probe.grid.isInflatedOccupied(wall_voxel), remember) << "remember " << remember;
    EXPECT_EQ(probe.grid.isInflatedOccupied(approach), remember) << "remember " << remember;
    // Seen head-on again and grazed again: the same answer (the bookkeeping neither leaks nor
    // double counts an inflation).
    probe.T_W_C = levelCamera(Vec3(-0.45, 0.05, 1.05), 0.0);
    for (int frame = 0; frame < 2; ++frame) probe.shoot(1.436f);
    ASSERT_TRUE(probe.grid.isOccupied(wall_voxel));
    EXPECT_TRUE(probe.grid.isInflatedOccupied(approach));
    probe.T_W_C = levelCamera(Vec3(0.95, -1.45, 1.05), kPi / 2);
    for (int frame = 0; frame < 2; ++frame) probe.shoot(5.0f);
    ASSERT_TRUE(probe.grid.isFree(wall_voxel));
    EXPECT_EQ(probe.grid.isInflatedOccupied(approach), remember) << "remember " << remember;
  }
  // setState is an exact write: freeing a remembered obstacle releases its inflation.
  {
    PixelProbe probe(probeConfig());
    probe.T_W_C = levelCamera(Vec3(-0.45, 0.05, 1.05), 0.0);
    for (int frame = 0; frame < 2; ++frame) probe.shoot(1.436f);
    probe.T_W_C = levelCamera(Vec3(0.95, -1.45, 1.05), kPi / 2);
    for (int frame = 0; frame < 2; ++frame) probe.shoot(5.0f);
    ASSERT_TRUE(probe.grid.isInflatedOccupied(approach));
    const Index3 wall = probe.grid.geometry().positionToIndex(wall_voxel);
    probe.grid.setState(wall, map::VoxelState::kFree);
    EXPECT_FALSE(probe.grid.isInflatedOccupied(approach));
  }
  // A voxel occupied by one hit only (a single grazing return) is not remembered.
  PixelProbe probe(probeConfig());
  probe.T_W_C = levelCamera(Vec3(-0.45, 0.05, 1.05), 0.0);
  probe.shoot(1.436f);
  ASSERT_TRUE(probe.grid.isOccupied(wall_voxel));
  probe.T_W_C = levelCamera(Vec3(0.95, -1.45, 1.05), kPi / 2);
  for (int frame = 0; frame < 2; ++frame) probe.shoot(5.0f);
  ASSERT_TRUE(probe.grid.isFree(wall_voxel));
  EXPECT_FALSE(probe.grid.isInflatedOccupied(approach));
}

TEST(DepthIntegration, FirstTouchRuleClassifiesAfterOneObservation) {
  PixelProbe probe(probeConfig());
  probe.shoot(2.0f);
  EXPECT_TRUE(probe.grid.isOccupied(Vec3(-0.45, 0.05, 1.05)));
  EXPECT_TRUE(probe.grid.isFree(Vec3(-1.45, 0.05, 1.05)));
  EXPECT_TRUE(probe.grid.isUnknown(Vec3(-0.35, 0.05, 1.05)));
  EXPECT_EQ(probe.grid.explorationCounts().occupied, 1);
  EXPECT_EQ(probe.grid.explorationCounts().known, 21);  // x in [-2.5, -0.4): 20 free + 1 occupied
  EXPECT_EQ(probe.grid.explorationCounts().free, 20);
}

TEST(DepthIntegration, BeyondMaxRangeAndNoReturnAreFreeUpToMaxRange) {
  for (const float d : {5.0f, 0.0f, std::numeric_limits<float>::infinity()}) {
    // Depth 0 means "no return" only with FUEL's reading (zero_depth_is_no_return).
    map::OccupancyConfig config = probeConfig();
    config.zero_depth_is_no_return = d == 0.0f;
    PixelProbe probe(config);
    probe.shoot(d);
    EXPECT_EQ(probe.grid.explorationCounts().occupied, 0) << d;
    EXPECT_TRUE(probe.grid.isFree(Vec3(-2.45 + 2.9, 0.05, 1.05))) << d;
    EXPECT_TRUE(probe.grid.isUnknown(Vec3(-2.45 + 3.1, 0.05, 1.05))) << d;
  }
  map::OccupancyConfig no_clear = probeConfig();
  no_clear.clear_no_return = false;
  PixelProbe probe(no_clear);
  probe.shoot(std::numeric_limits<float>::infinity());
  EXPECT_EQ(probe.grid.explorationCounts().known, 0);
  EXPECT_EQ(probe.grid.lastIntegrationStats().pixels_skipped, 1);
}

TEST(DepthIntegration, ZeroDepthIsSkippedByDefault) {
  // The simulator and a RealSense report 0 for a surface closer than the near clip: clearing
  // space along that ray would erase the obstacle in front of the camera.
  PixelProbe probe(probeConfig());
  probe.shoot(0.0f);
  EXPECT_EQ(probe.grid.explorationCounts().known, 0);
  EXPECT_EQ(probe.grid.lastIntegrationStats().pixels_skipped, 1);
}

TEST(DepthIntegration, InvalidPixelsAreSkipped) {
  for (const float d : {std::numeric_limits<float>::quiet_NaN(), -1.0f,
                        -std::numeric_limits<float>::infinity(), 0.1f}) {
    PixelProbe probe(probeConfig());
    probe.shoot(d);
    EXPECT_EQ(probe.grid.explorationCounts().known, 0) << d;
    EXPECT_EQ(probe.grid.lastIntegrationStats().pixels_skipped, 1) << d;
    EXPECT_EQ(probe.grid.lastIntegrationStats().pixels_used, 0) << d;
  }
}

TEST(DepthIntegration, BadInputThrowsOrIsIgnored) {
  map::OccupancyGrid grid({}, kMap, kExplore);
  const CameraIntrinsics intrinsics;
  const Transform T = levelCamera(Vec3(0, 0, 1), 0.0);
  EXPECT_THROW(grid.integrateDepth(DepthImage(), intrinsics, T), Error);
  EXPECT_THROW(grid.integrateDepth(DepthImage(640, 480, 1.0f), intrinsics, T), Error);
  CameraIntrinsics zero_focal = intrinsics;
  zero_focal.fx = 0.0;
  EXPECT_THROW(grid.integrateDepth(DepthImage(848, 480, 1.0f), zero_focal, T), Error);
  Transform nan_pose = T;
  nan_pose.translation().x() = std::nan("");
  EXPECT_THROW(grid.integrateDepth(DepthImage(848, 480, 1.0f), intrinsics, nan_pose), Error);
  Transform scaled = T;
  scaled.linear() *= 2.0;
  EXPECT_THROW(grid.integrateDepth(DepthImage(848, 480, 1.0f), intrinsics, scaled), Error);
  // Camera outside the map: frame ignored.
  const IndexBox box =
      grid.integrateDepth(DepthImage(848, 480, 1.0f), intrinsics, levelCamera(Vec3(10, 0, 1), 0.0));
  EXPECT_TRUE(box.empty());
  EXPECT_TRUE(grid.lastIntegrationStats().camera_outside_map);
  EXPECT_EQ(grid.explorationCounts().known, 0);
}

TEST(DepthIntegration, RaysLeavingTheMapAreClippedAndFree) {
  map::OccupancyGrid grid({}, kMap, kExplore);
  const CameraIntrinsics intrinsics;
  // Near the +x map face looking out: everything is free space clipped at the border.
  const Transform T = levelCamera(Vec3(2.5, 0.05, 1.05), 0.0);
  const IndexBox box = grid.integrateDepth(
      DepthImage(848, 480, std::numeric_limits<float>::infinity()), intrinsics, T);
  ASSERT_FALSE(box.empty());
  EXPECT_EQ(box.max.x(), grid.geometry().dims().x());
  EXPECT_TRUE(grid.isFree(Vec3(2.95, 0.05, 1.05)));
  EXPECT_EQ(grid.explorationCounts().occupied, 0);
}

TEST(DepthIntegration, ChangedVoxelsLieInTheUpdateBox) {
  map::OccupancyGrid grid({}, kMap, kExplore);
  const GridGeometry& g = grid.geometry();
  const CameraIntrinsics intrinsics;
  const AnalyticScene scene = boxRoom();
  const Transform first = levelCamera(Vec3(-0.95, -0.45, 1.05), 0.1);
  grid.integrateDepth(scene.render(intrinsics, first), intrinsics, first);
  std::vector<float> before(static_cast<std::size_t>(g.numVoxels()));
  std::vector<bool> inflated_before(static_cast<std::size_t>(g.numVoxels()));
  for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
    before[static_cast<std::size_t>(a)] = grid.logOddsAt(a);
    inflated_before[static_cast<std::size_t>(a)] = grid.isInflatedOccupiedAt(a);
  }
  const Transform second = levelCamera(Vec3(0.0, -1.0, 1.2), 1.8);
  const IndexBox box = grid.integrateDepth(scene.render(intrinsics, second), intrinsics, second);
  int changed = 0;
  for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
    if (grid.logOddsAt(a) != before[static_cast<std::size_t>(a)]) {
      ++changed;
      ASSERT_TRUE(box.contains(g.addressToIndex(a)));
    }
    if (grid.isInflatedOccupiedAt(a) != inflated_before[static_cast<std::size_t>(a)]) {
      ASSERT_TRUE(box.inflated(grid.config().inflationVoxels()).contains(g.addressToIndex(a)));
    }
  }
  EXPECT_GT(changed, 1000);
  EXPECT_LT(box.volume(), g.numVoxels());
}

TEST(DepthIntegration, IncrementalInflationAndCountsMatchBruteForce) {
  for (const bool remember : {false, true}) {
    map::OccupancyConfig config;
    config.remember_obstacles = remember;
    map::OccupancyGrid grid(config, kMap, kExplore);
    const GridGeometry& g = grid.geometry();
    const CameraIntrinsics intrinsics;
    const AnalyticScene scene = boxRoom();
    // Several frames, so voxels turn occupied and back to free (inflation counts go up and down,
    // or stay with remember_obstacles: then a voxel ever at the upper clamp inflates). Each view
    // twice, so its hits reach the upper clamp (confirmed obstacles).
    const Transform views[] = {
        levelCamera(Vec3(-0.95, -0.45, 1.05), 0.1), levelCamera(Vec3(0.0, -1.0, 1.2), 1.8),
        levelCamera(Vec3(0.4, 1.2, 0.8), -2.5), levelCamera(Vec3(-0.95, -0.45, 1.05), 0.4)};
    std::vector<Transform> poses;
    for (const Transform& T : views) poses.insert(poses.end(), {T, T});
    std::vector<char> ever_confirmed(static_cast<std::size_t>(g.numVoxels()), 0);
    for (const Transform& T : poses) {
      grid.integrateDepth(scene.render(intrinsics, T), intrinsics, T);
      for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
        // One update per voxel per frame: a confirmed obstacle is at the upper clamp after one.
        if (grid.logOddsAt(a) >= config.logOddsMax())
          ever_confirmed[static_cast<std::size_t>(a)] = 1;
      }
    }
    const auto inflates = [&](const Index3& i) {
      if (!g.contains(i)) return false;
      return grid.isOccupied(i) ||
             (remember && ever_confirmed[static_cast<std::size_t>(g.indexToAddress(i))] != 0);
    };
    const int k = grid.config().inflationVoxels();
    const int k_unknown = grid.config().unknownClearanceVoxels();
    ASSERT_LT(k_unknown, k);  // so one loop over the inflation cube covers both
    map::ExplorationCounts counts;
    int near_unknown_voxels = 0;
    int remembered_only = 0;  // inflated by a voxel that is no longer occupied
    for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
      const Index3 i = g.addressToIndex(a);
      bool near_obstacle = false, near_occupied = false, near_unknown = false;
      for (int dx = -k; dx <= k; ++dx) {
        for (int dy = -k; dy <= k; ++dy) {
          for (int dz = -k; dz <= k; ++dz) {
            const Index3 j = i + Index3(dx, dy, dz);
            near_obstacle = near_obstacle || inflates(j);
            near_occupied = near_occupied || grid.isOccupied(j);
            const bool in_unknown_cube =
                std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) <= k_unknown;
            near_unknown = near_unknown || (in_unknown_cube && grid.isUnknown(j));
          }
        }
      }
      ASSERT_EQ(grid.isInflatedOccupiedAt(a), near_obstacle) << i.transpose();
      ASSERT_EQ(grid.isNearUnknownAt(a), near_unknown) << i.transpose();
      near_unknown_voxels += near_unknown ? 1 : 0;
      remembered_only += near_obstacle && !near_occupied ? 1 : 0;
      if (grid.inExplorationBox(i)) {
        counts.free += grid.isFreeAt(a) ? 1 : 0;
        counts.occupied += grid.isOccupiedAt(a) ? 1 : 0;
      }
    }
    EXPECT_EQ(grid.explorationCounts().free, counts.free);
    EXPECT_EQ(grid.explorationCounts().occupied, counts.occupied);
    EXPECT_EQ(grid.explorationCounts().known, counts.free + counts.occupied);
    EXPECT_GT(counts.occupied, 1000);
    // Both answers occur: the room is partly seen.
    EXPECT_GT(near_unknown_voxels, 0);
    EXPECT_LT(near_unknown_voxels, g.numVoxels());
    // The frames do clear once-occupied voxels, so the two settings are both exercised.
    if (remember) {
      EXPECT_GT(remembered_only, 0);
    } else {
      EXPECT_EQ(remembered_only, 0);
    }
  }
}

TEST(DepthIntegration, Deterministic) {
  const CameraIntrinsics intrinsics;
  const AnalyticScene scene = boxRoom();
  const Transform T = levelCamera(Vec3(0.0, -1.0, 1.2), 1.8);
  const DepthImage depth = scene.render(intrinsics, T);
  map::OccupancyGrid a({}, kMap, kExplore);
  map::OccupancyGrid b({}, kMap, kExplore);
  a.integrateDepth(depth, intrinsics, T);
  b.integrateDepth(depth, intrinsics, T);
  for (VoxelAddress v = 0; v < a.geometry().numVoxels(); ++v) {
    ASSERT_EQ(a.logOddsAt(v), b.logOddsAt(v));
  }
}

}  // namespace
}  // namespace stem
