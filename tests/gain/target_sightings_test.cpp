#include "stem/gain/target_sightings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "gain_test_util.h"
#include "stem/core/error.h"
#include "stem/core/pose.h"
#include "stem/frontier/frontier_map.h"
#include "stem/map/occupancy_grid.h"

namespace stem::gain {
namespace {

const AlignedBox kMap{Vec3(0, 0, 0), Vec3(6.0, 4.0, 2.0)};  // 60 x 40 x 20 voxels at 0.1 m
const Transform kMount = cameraMount(Vec3(0.065, 0.0, 0.065));
constexpr SegmentationValue kTarget = 3;

/// D455 intrinsics scaled to 106 x 60.
CameraIntrinsics smallCamera() {
  CameraIntrinsics c;
  c.fx /= 8, c.fy /= 8, c.cx /= 8, c.cy /= 8;
  c.width = 106, c.height = 60;
  c.max_range_m = 6.0;
  return c;
}

using test::fill;

map::OccupancyConfig noFloor() {
  map::OccupancyConfig c;
  c.floor_is_solid = false;
  return c;
}

/// A known-free world: the grid, a frontier map (its viewpoint test) and the sightings.
struct World {
  map::OccupancyGrid grid{noFloor(), kMap, kMap};
  frontier::FrontierMap frontiers{frontier::FrontierConfig{}, grid};
  TargetSightings sightings{TargetSightingConfig{}, smallCamera(), kMount};
  World() { fill(grid, Index3::Zero(), grid.geometry().dims(), map::VoxelState::kFree); }
};

/// A frame of the small camera on a body at `body_W` looking along +x: no return everywhere, a
/// 3 x 3 patch of target pixels at depth `target_depth_m` in the image centre (none when <= 0).
struct Frame {
  DepthImage depth{smallCamera().width, smallCamera().height,
                   std::numeric_limits<float>::infinity()};
  LabelImage labels{smallCamera().width, smallCamera().height, 0};
  Transform T_W_C;
  Frame(const Vec3& body_W, float target_depth_m)
      : T_W_C(Pose{body_W, 0.0}.toTransform() * kMount) {
    if (target_depth_m <= 0) return;
    const CameraIntrinsics c = smallCamera();
    const int u0 = static_cast<int>(std::lround(c.cx)), v0 = static_cast<int>(std::lround(c.cy));
    for (int v = v0 - 1; v <= v0 + 1; ++v) {
      for (int u = u0 - 1; u <= u0 + 1; ++u) {
        depth.at(u, v) = target_depth_m;
        labels.at(u, v) = kTarget;
      }
    }
  }
};

using test::expectErrorNaming;

TEST(TargetSightings, TargetPixelsOpenASightingAtTheirCentroid) {
  World w;
  const Frame f(Vec3(1.0, 2.0, 1.0), 3.0f);
  w.sightings.observe(f.depth, f.labels, kTarget, f.T_W_C, 0.0, w.grid);
  ASSERT_EQ(w.sightings.sightings().size(), 1u);
  const TargetSighting& s = w.sightings.sightings()[0];
  EXPECT_TRUE(s.open);
  EXPECT_EQ(s.points, 9);
  // Camera at (1.065, 2, 1.065); the patch straddles the principal point, 3 m ahead.
  EXPECT_NEAR(s.position_W.x(), 4.065, 1e-6);
  EXPECT_NEAR(s.position_W.y(), 2.0, 0.05);
  EXPECT_NEAR(s.position_W.z(), 1.065, 0.05);
}

TEST(TargetSightings, NearbyPixelsMergeAndDistantOnesOpenAnother) {
  World w;
  const Frame a(Vec3(1.0, 2.0, 1.0), 3.0f), b(Vec3(1.0, 2.0, 1.0), 3.4f);
  const Frame far(Vec3(1.0, 2.0, 1.0), 4.6f);  // 1.6 m beyond the first: > merge_radius_m
  w.sightings.observe(a.depth, a.labels, kTarget, a.T_W_C, 0.0, w.grid);
  w.sightings.observe(b.depth, b.labels, kTarget, b.T_W_C, 0.1, w.grid);
  ASSERT_EQ(w.sightings.sightings().size(), 1u);
  EXPECT_EQ(w.sightings.sightings()[0].points, 18);
  EXPECT_NEAR(w.sightings.sightings()[0].position_W.x(), 4.265, 1e-6) << "point-weighted mean";
  w.sightings.observe(far.depth, far.labels, kTarget, far.T_W_C, 0.2, w.grid);
  ASSERT_EQ(w.sightings.sightings().size(), 2u);
  EXPECT_NEAR(w.sightings.sightings()[1].position_W.x(), 5.665, 1e-6);
}

TEST(TargetSightings, ALookFromCloseByClosesItForGood) {
  World w;
  const Frame seen(Vec3(1.0, 2.0, 1.0), 3.0f);
  w.sightings.observe(seen.depth, seen.labels, kTarget, seen.T_W_C, 0.0, w.grid);
  // The person's own surface does not block the look at it.
  fill(w.grid, Index3(40, 19, 10), Index3(41, 22, 13), map::VoxelState::kOccupied);
  EXPECT_FALSE(w.sightings.sightings()[0].voxels.empty());
  // 1.0 m in front of it, nothing labelled: looked at closely without the target.
  const Frame close(Vec3(3.0, 2.0, 1.0), 0.0f);
  w.sightings.observe(close.depth, close.labels, kTarget, close.T_W_C, 1.0, w.grid);
  ASSERT_EQ(w.sightings.sightings().size(), 1u);
  EXPECT_FALSE(w.sightings.sightings()[0].open);
  // Target pixels at the same spot again do not reopen it.
  w.sightings.observe(seen.depth, seen.labels, kTarget, seen.T_W_C, 2.0, w.grid);
  EXPECT_EQ(w.sightings.sightings().size(), 1u);
  EXPECT_FALSE(w.sightings.sightings()[0].open);
}

TEST(TargetSightings, AWallInBetweenOrALookFromAfarKeepsItOpen) {
  World w;
  const Frame seen(Vec3(1.0, 2.0, 1.0), 3.0f);
  w.sightings.observe(seen.depth, seen.labels, kTarget, seen.T_W_C, 0.0, w.grid);
  // A wall at x = 3.9-4.0 m, right in front of the sighting's voxels at x = 4.0-4.1 m.
  fill(w.grid, Index3(39, 0, 0), Index3(40, 40, 20), map::VoxelState::kOccupied);
  const Frame behind(Vec3(2.5, 2.0, 1.0), 0.0f);  // camera 1.5 m from it, behind the wall
  w.sightings.observe(behind.depth, behind.labels, kTarget, behind.T_W_C, 1.0, w.grid);
  EXPECT_TRUE(w.sightings.sightings()[0].open);
  const Frame afar(Vec3(1.5, 2.0, 1.0), 0.0f);  // 2.5 m: beyond close_range_m
  fill(w.grid, Index3(39, 0, 0), Index3(40, 40, 20), map::VoxelState::kFree);
  w.sightings.observe(afar.depth, afar.labels, kTarget, afar.T_W_C, 2.0, w.grid);
  EXPECT_TRUE(w.sightings.sightings()[0].open);
  // ... until max_age_s have passed.
  w.sightings.observe(afar.depth, afar.labels, kTarget, afar.T_W_C, 60.5, w.grid);
  EXPECT_FALSE(w.sightings.sightings()[0].open);
}

TEST(TargetSightings, ViewpointLooksAtItFromTheInnerRingNearestToTheVehicle) {
  World w;
  const Frame seen(Vec3(1.0, 2.0, 1.0), 3.0f);
  w.sightings.observe(seen.depth, seen.labels, kTarget, seen.T_W_C, 0.0, w.grid);
  const Vec3 s = w.sightings.sightings()[0].position_W;
  const auto vp = w.sightings.viewpoint(0, w.grid, w.frontiers, Vec3(1.0, 2.0, 1.0));
  ASSERT_TRUE(vp.has_value());
  EXPECT_EQ(vp->sighting, 0);
  EXPECT_NEAR((vp->position_W - s).head<2>().norm(), 1.0, 1e-9) << "inner ring";
  EXPECT_LT(vp->position_W.x(), s.x()) << "on the vehicle's side";
  EXPECT_NEAR(vp->position_W.z(), s.z(), 1e-9) << "the height offset nearest to the vehicle";
  const Vec3 d = s - vp->position_W;
  EXPECT_NEAR(vp->yaw_rad, std::atan2(d.y(), d.x()), 1e-9) << "facing it";
  // Nothing known around it: no viewpoint; closed and unknown ids: none either.
  World unknown;
  unknown.sightings.observe(seen.depth, seen.labels, kTarget, seen.T_W_C, 0.0, unknown.grid);
  fill(unknown.grid, Index3::Zero(), unknown.grid.geometry().dims(), map::VoxelState::kUnknown);
  EXPECT_FALSE(unknown.sightings.viewpoint(0, unknown.grid, unknown.frontiers, Vec3(1, 2, 1)));
  EXPECT_FALSE(w.sightings.viewpoint(7, w.grid, w.frontiers, Vec3(1, 2, 1)));
  w.sightings.postpone(0, 5.0);
  EXPECT_EQ(w.sightings.sightings()[0].postponed_until_s, 5.0);
}

TEST(TargetSightings, BadFramesAddNothing) {
  World w;
  Frame f(Vec3(1.0, 2.0, 1.0), 3.0f);
  // Non-finite and negative depth at the target pixels are skipped.
  for (int v = 0; v < f.depth.height(); ++v) {
    for (int u = 0; u < f.depth.width(); ++u) {
      if (f.labels.at(u, v) == kTarget) f.depth.at(u, v) = (u + v) % 2 ? NAN : -1.0f;
    }
  }
  w.sightings.observe(f.depth, f.labels, kTarget, f.T_W_C, 0.0, w.grid);
  EXPECT_TRUE(w.sightings.sightings().empty());
  // Images of another size, an empty one, or no target label: ignored.
  const Frame ok(Vec3(1.0, 2.0, 1.0), 3.0f);
  const DepthImage small(10, 10, 3.0f);
  w.sightings.observe(small, ok.labels, kTarget, ok.T_W_C, 0.0, w.grid);
  w.sightings.observe(DepthImage{}, ok.labels, kTarget, ok.T_W_C, 0.0, w.grid);
  w.sightings.observe(ok.depth, ok.labels, kBackground, ok.T_W_C, 0.0, w.grid);
  EXPECT_TRUE(w.sightings.sightings().empty());
}

TEST(TargetSightings, ImpossibleParametersNameTheField) {
  TargetSightingConfig c;
  c.belief = 1.0;
  expectErrorNaming([&] { c.validate(); }, "TargetSightingConfig.belief");
  c = {};
  c.ring_radii_m = {1.0, 2.0};  // beyond close_range_m 1.6: arriving would not close it
  expectErrorNaming([&] { c.validate(); }, "TargetSightingConfig.ring_radii_m");
  c = {};
  c.height_offsets_m.clear();
  expectErrorNaming([&] { c.validate(); }, "TargetSightingConfig.height_offsets_m");
  c = {};
  c.image_margin = 0.5;
  expectErrorNaming([&] { c.validate(); }, "TargetSightingConfig.image_margin");
  c = {};
  c.approach_radius_m = std::nan("");
  expectErrorNaming([&] { TargetSightings(c, smallCamera(), kMount); },
                    "TargetSightingConfig.approach_radius_m");
}

}  // namespace
}  // namespace stem::gain
