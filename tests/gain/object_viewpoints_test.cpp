#include "stem/gain/object_viewpoints.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gain_test_util.h"
#include "stem/core/error.h"
#include "stem/core/pose.h"
#include "stem/frontier/frontier_map.h"
#include "stem/gain/frontier_diffusion.h"
#include "stem/gain/object_finder.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/priority_grid.h"

namespace stem::gain {
namespace {

const AlignedBox kMap{Vec3(0, 0, 0), Vec3(4.0, 4.0, 1.6)};      // 40 x 40 x 16 voxels at 0.1 m
const Transform kMount = cameraMount(Vec3(0.065, 0.0, 0.065));  // the original's camera mount

using test::expectErrorNaming;

using test::fill;

/// Inflation by the radius alone (2 voxels) and no floor prior: the voxel-exact cases below.
map::OccupancyConfig exactInflation() {
  map::OccupancyConfig c;
  c.inflation_margin_voxels = 0;
  c.floor_is_solid = false;
  return c;
}

/// A known-free world with the pieces the tests add; frontiers and diffusion on demand.
struct World {
  map::OccupancyGrid occupancy;
  map::PriorityGrid priorities{map::PriorityConfig{}, occupancy.geometry()};
  frontier::FrontierMap frontiers;
  FrontierDiffusion diffusion{DiffusionConfig{}, occupancy.geometry()};

  explicit World(const AlignedBox& exploration = kMap)
      : occupancy(exactInflation(), kMap, exploration),
        frontiers(frontier::FrontierConfig{}, occupancy) {
    fill(occupancy, Index3::Zero(), occupancy.geometry().dims(), map::VoxelState::kFree);
  }
  /// Updates the frontier structure and diffuses every frontier voxel (paper mode).
  void refresh() {
    frontiers.updateAll(occupancy);
    std::vector<VoxelAddress> voxels;
    for (VoxelAddress a = 0; a < occupancy.geometry().numVoxels(); ++a) {
      if (frontiers.isFrontier(a)) voxels.push_back(a);
    }
    diffusion.diffuse(priorities, voxels);
  }
  VoxelAddress address(const Index3& i) const { return occupancy.geometry().indexToAddress(i); }
};

/// Object with the box of voxels [lo, hi) padded by 0.02 m (as the finder makes them).
SemanticObject objectOfVoxels(std::int64_t id, const Index3& lo, const Index3& hi,
                              double priority = 6.0) {
  SemanticObject o;
  o.id = id;
  o.box_W = {lo.cast<double>() * 0.1 + Vec3::Constant(0.05 - 0.02),
             hi.cast<double>() * 0.1 - Vec3::Constant(0.05 - 0.02)};
  o.priority = priority;
  o.voxels = (hi - lo).prod();
  return o;
}

/// The 2 x 2 x 2-voxel object centred at (2, 2, 0.6): box 0.14 m on each side.
SemanticObject centreObject(std::int64_t id = 0) {
  return objectOfVoxels(id, Index3(19, 19, 5), Index3(21, 21, 7));
}

ObjectViewpointConfig keepEverything() {
  ObjectViewpointConfig c;
  c.min_gain = -1.0;
  c.max_viewpoints_per_object = 100;
  return c;
}

TEST(ObjectViewpointConfig, DefaultsAreTheOriginalStemValues) {
  const ObjectViewpointConfig c;
  EXPECT_EQ(c.num_rings, 2);
  EXPECT_DOUBLE_EQ(c.ring_step_m, 0.4);
  EXPECT_EQ(c.num_azimuths, 12);
  EXPECT_DOUBLE_EQ(c.height_offset_m, 0.1);
  EXPECT_DOUBLE_EQ(c.clearance_m, 0.3);
  EXPECT_DOUBLE_EQ(c.min_height_m, 0.3);
  EXPECT_DOUBLE_EQ(c.dedup_distance_m, 0.4);
  EXPECT_DOUBLE_EQ(c.dedup_yaw_rad, 0.7);
  EXPECT_EQ(c.gain_half_extent_m, Vec3(1.0, 1.0, 0.5));
  EXPECT_DOUBLE_EQ(c.gain_max_distance_m, 3.0);
  EXPECT_DOUBLE_EQ(c.blocking_diffusion, 1.0);
  EXPECT_DOUBLE_EQ(c.min_gain, 40.0);
  EXPECT_EQ(c.max_viewpoints_per_object, 3);
  EXPECT_NO_THROW(c.validate());
}

TEST(ObjectViewpointConfig, RejectsBadValuesNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto bad = [](auto mutate, const std::string& field) {
    ObjectViewpointConfig c;
    mutate(c);
    expectErrorNaming([&] { c.validate(); }, "ObjectViewpointConfig." + field);
    expectErrorNaming([&] { ObjectViewpointPlanner p(c, CameraIntrinsics{}, kMount); },
                      "ObjectViewpointConfig." + field);
  };
  bad([](auto& c) { c.num_rings = 0; }, "num_rings");
  bad([](auto& c) { c.ring_step_m = 0.0; }, "ring_step_m");
  bad([](auto& c) { c.num_azimuths = 0; }, "num_azimuths");
  bad([&](auto& c) { c.height_offset_m = nan; }, "height_offset_m");
  bad([](auto& c) { c.clearance_m = -0.1; }, "clearance_m");
  bad([](auto& c) { c.clearance_z_m = -0.1; }, "clearance_z_m");
  bad([&](auto& c) { c.min_height_m = nan; }, "min_height_m");
  bad([](auto& c) { c.dedup_distance_m = -1.0; }, "dedup_distance_m");
  bad([](auto& c) { c.dedup_yaw_rad = 4.0; }, "dedup_yaw_rad");
  bad([](auto& c) { c.gain_half_extent_m = Vec3(1, 0, 1); }, "gain_half_extent_m");
  bad([](auto& c) { c.gain_max_distance_m = 0.0; }, "gain_max_distance_m");
  bad([&](auto& c) { c.blocking_diffusion = nan; }, "blocking_diffusion");
  bad([&](auto& c) { c.min_gain = nan; }, "min_gain");
  bad([](auto& c) { c.max_viewpoints_per_object = 0; }, "max_viewpoints_per_object");
}

TEST(ObjectViewpointPlanner, RejectsBadCameraAndMount) {
  CameraIntrinsics camera;
  camera.fx = 0.0;
  expectErrorNaming([&] { ObjectViewpointPlanner p({}, camera, kMount); }, "CameraIntrinsics.fx");
  Transform broken = kMount;
  broken.translation().x() = std::numeric_limits<double>::infinity();
  expectErrorNaming([&] { ObjectViewpointPlanner p({}, CameraIntrinsics{}, broken); },
                    "T_B_C is not finite");
}

TEST(ObjectViewpointPlanner, RadiusFramesTheBindingSideFromTheCamera) {
  const ObjectViewpointPlanner p({}, CameraIntrinsics{}, kMount);
  const double f = 427.75729;
  // Cube of 0.14 m: the height binds (0.14 f / 480 > 0.14 f / 848).
  EXPECT_NEAR(p.viewingRadius(centreObject()), 0.14 * f / 480 + 0.065 + 0.07, 1e-12);
  // A flat wide box 1.0 x 1.2 x 0.1: the shorter horizontal side binds.
  SemanticObject flat;
  flat.box_W = {Vec3(0, 0, 0), Vec3(1.0, 1.2, 0.1)};
  flat.priority = 3.0;
  EXPECT_NEAR(p.viewingRadius(flat), 1.0 * f / 848 + 0.065 + 0.6, 1e-12);
  // Without the forward mount offset the radius shrinks by exactly 0.065 m.
  const ObjectViewpointPlanner centred({}, CameraIntrinsics{}, cameraMount(Vec3::Zero()));
  EXPECT_NEAR(centred.viewingRadius(flat), 1.0 * f / 848 + 0.6, 1e-12);
}

TEST(ObjectViewpointPlanner, CandidatesAreTwoRingsOfTwelveFacingTheObject) {
  const ObjectViewpointPlanner p({}, CameraIntrinsics{}, kMount);
  const SemanticObject o = centreObject(5);
  const double r0 = p.viewingRadius(o);
  const auto c = p.candidates(o);
  ASSERT_EQ(c.size(), 24u);
  EXPECT_TRUE(c[0].position_W.isApprox(Vec3(2.0 - r0, 2.0, 0.7)));
  EXPECT_NEAR(c[0].yaw_rad, 0.0, 1e-12);
  EXPECT_NEAR(c[3].position_W.y(), 2.0 - r0, 1e-12);  // phi = -pi/2
  EXPECT_NEAR(c[3].yaw_rad, kPi / 2, 1e-12);
  EXPECT_TRUE(c[12].position_W.isApprox(Vec3(2.0 - r0 - 0.4, 2.0, 0.7)));
  for (std::size_t k = 0; k < c.size(); ++k) {
    const Vec3 d = o.centroid_W() - c[k].position_W;
    EXPECT_NEAR(angleDistance(std::atan2(d.y(), d.x()), c[k].yaw_rad), 0.0, 1e-9) << k;
    EXPECT_NEAR(d.head<2>().norm(), r0 + (k >= 12 ? 0.4 : 0.0), 1e-9) << k;
    EXPECT_NEAR(c[k].position_W.z(), 0.7, 1e-12);
    EXPECT_EQ(c[k].object, 5);
    EXPECT_EQ(c[k].candidate, static_cast<int>(k));
  }
  // Azimuths are 30 degrees apart, the last at +150 degrees.
  const Vec3 d11 = c[11].position_W - o.centroid_W();
  EXPECT_NEAR(std::atan2(d11.y(), d11.x()), 5 * kPi / 6, 1e-9);
}

TEST(ObjectViewpointPlanner, AdmissibilityChecksHeightClearanceObstaclesAndFraming) {
  World w;
  const ObjectViewpointPlanner p({}, CameraIntrinsics{}, kMount);
  const SemanticObject o = centreObject();
  const auto c = p.candidates(o);
  // Ring 1, phi = -pi: body at (1.340, 2, 0.7), voxel (13, 20, 7), looking +x.
  const Vec3 q = c[12].position_W;
  ASSERT_EQ(w.occupancy.geometry().positionToIndex(q), Index3(13, 20, 7));
  EXPECT_TRUE(p.isAdmissible(w.occupancy, o, q, c[12].yaw_rad));
  // Ring 0 is so close that the lower box corners leave the image (0.235 m below the camera at
  // 0.125 m depth): never admissible.
  for (int k = 0; k < 12; ++k)
    EXPECT_FALSE(p.isAdmissible(w.occupancy, o, c[k].position_W, c[k].yaw_rad));
  // Looking away from the object: the corners are behind the camera.
  EXPECT_FALSE(p.isAdmissible(w.occupancy, o, q, kPi));

  // Unknown within 3 voxels in x / y or 2 in z (clearance_z_m 0.21) rejects, farther does not.
  const auto withState = [&](const Index3& i, map::VoxelState s) {
    w.occupancy.setState(i, s);
    const bool ok = p.isAdmissible(w.occupancy, o, q, c[12].yaw_rad);
    w.occupancy.setState(i, map::VoxelState::kFree);
    return ok;
  };
  EXPECT_FALSE(withState(Index3(10, 20, 7), map::VoxelState::kUnknown));
  EXPECT_TRUE(withState(Index3(9, 20, 7), map::VoxelState::kUnknown));
  EXPECT_FALSE(withState(Index3(13, 23, 8), map::VoxelState::kUnknown));
  EXPECT_TRUE(withState(Index3(13, 24, 7), map::VoxelState::kUnknown));
  EXPECT_FALSE(withState(Index3(13, 20, 8), map::VoxelState::kUnknown));
  EXPECT_FALSE(withState(Index3(13, 20, 5), map::VoxelState::kUnknown));
  EXPECT_TRUE(withState(Index3(13, 20, 10), map::VoxelState::kUnknown));
  EXPECT_TRUE(withState(Index3(13, 20, 4), map::VoxelState::kUnknown));
  // Inflated-occupied (within 2 voxels of an obstacle) rejects; a known obstacle at 3 does not.
  EXPECT_FALSE(withState(Index3(11, 20, 7), map::VoxelState::kOccupied));
  EXPECT_TRUE(withState(Index3(10, 20, 7), map::VoxelState::kOccupied));

  // Minimum height.
  ObjectViewpointConfig high;
  high.min_height_m = 0.75;
  EXPECT_FALSE(ObjectViewpointPlanner(high, CameraIntrinsics{}, kMount)
                   .isAdmissible(w.occupancy, o, q, c[12].yaw_rad));
  high.min_height_m = 0.7;
  EXPECT_TRUE(ObjectViewpointPlanner(high, CameraIntrinsics{}, kMount)
                  .isAdmissible(w.occupancy, o, q, c[12].yaw_rad));
  // Exploration box.
  World boxed(AlignedBox{Vec3(1.5, 0, 0), Vec3(4, 4, 1.6)});
  EXPECT_FALSE(p.isAdmissible(boxed.occupancy, o, q, c[12].yaw_rad));

  const double nan = std::numeric_limits<double>::quiet_NaN();
  expectErrorNaming([&] { p.isAdmissible(w.occupancy, o, Vec3(nan, 0, 0), 0.0); },
                    "non-finite viewpoint pose");
  SemanticObject empty = o;
  empty.box_W.max = empty.box_W.min;
  expectErrorNaming([&] { p.isAdmissible(w.occupancy, empty, q, 0.0); }, "object 0");
}

/// The row scene: an unknown tube (20..28, 19, 6); its frontier row (20..28, 18, 6) is seen end-on
/// by a camera at (1.0, 1.85, 0.65) looking +x; the gain region is exactly that row.
struct RowScene {
  World w;
  SemanticObject object;
  ObjectViewpointConfig config;
  Vec3 body = Vec3(0.935, 1.85, 0.585);  // camera = body + (0.065, 0, 0.065)

  RowScene() {
    fill(w.occupancy, Index3(20, 19, 6), Index3(29, 19 + 1, 7), map::VoxelState::kUnknown);
    w.refresh();
    object.id = 3;
    object.box_W = {Vec3(2.40, 1.80, 0.60), Vec3(2.50, 1.90, 0.70)};  // centroid (2.45, 1.85, 0.65)
    object.priority = 6.0;
    config.gain_half_extent_m = Vec3(0.42, 0.01, 0.01);  // voxels (20..28, 18, 6)
  }
  double gain(const ObjectViewpointConfig& c, double yaw = 0.0) const {
    return ObjectViewpointPlanner(c, CameraIntrinsics{}, kMount)
        .gain(w.occupancy, w.frontiers, w.diffusion, object, body, yaw);
  }
};

TEST(ObjectViewpointPlanner, GainSumsDiffusionOfVisibleFrontierVoxels) {
  RowScene s;
  for (int x = 20; x <= 28; ++x)
    ASSERT_TRUE(s.w.frontiers.isFrontier(s.w.address(Index3(x, 18, 6))));
  ASSERT_FALSE(s.w.frontiers.isFrontier(s.w.address(Index3(19, 18, 6))));
  ASSERT_TRUE(ObjectViewpointPlanner(s.config, CameraIntrinsics{}, kMount)
                  .cameraPose(s.body, 0.0)
                  .translation()
                  .isApprox(Vec3(1.0, 1.85, 0.65)));
  // No priorities: D = 1 everywhere, no frontier blocks (1 is not > 1): 9 voxels.
  EXPECT_DOUBLE_EQ(s.gain(s.config), 9.0);
  // Range: only the 5 voxels within 1.5 m of the camera (centres 2.05 .. 2.45).
  ObjectViewpointConfig near = s.config;
  near.gain_max_distance_m = 1.5;
  EXPECT_DOUBLE_EQ(s.gain(near), 5.0);
  // Facing away: nothing in the image.
  EXPECT_DOUBLE_EQ(s.gain(s.config, kPi), 0.0);

  // A priority 6 two voxels beside the row gives D = 6 to (22..26, 18, 6). Those block the rays
  // of the voxels behind them: visible are 20 (D 1), 21 (D 1) and 22 (D 6).
  s.w.priorities.setPriority(Index3(24, 16, 6), 6.0f);
  s.w.refresh();
  ASSERT_DOUBLE_EQ(s.w.diffusion.value(s.w.address(Index3(22, 18, 6))), 6.0);
  ASSERT_DOUBLE_EQ(s.w.diffusion.value(s.w.address(Index3(21, 18, 6))), 1.0);
  EXPECT_DOUBLE_EQ(s.gain(s.config), 8.0);
  // With a blocking threshold above 6 every voxel counts: 4 x 1 + 5 x 6.
  ObjectViewpointConfig transparent = s.config;
  transparent.blocking_diffusion = 6.5;
  EXPECT_DOUBLE_EQ(s.gain(transparent), 34.0);

  // Occupied or unknown voxels on the line of sight block everything.
  s.w.occupancy.setState(Index3(15, 18, 6), map::VoxelState::kOccupied);
  EXPECT_DOUBLE_EQ(s.gain(transparent), 0.0);
  s.w.occupancy.setState(Index3(15, 18, 6), map::VoxelState::kUnknown);
  EXPECT_DOUBLE_EQ(s.gain(transparent), 0.0);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ObjectViewpointPlanner p(s.config, CameraIntrinsics{}, kMount);
  expectErrorNaming(
      [&] { p.gain(s.w.occupancy, s.w.frontiers, s.w.diffusion, s.object, s.body, nan); },
      "non-finite viewpoint pose");
  const FrontierDiffusion other(DiffusionConfig{},
                                GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.1));
  expectErrorNaming([&] { p.gain(s.w.occupancy, s.w.frontiers, other, s.object, s.body, 0.0); },
                    "share their geometry");
}

/// A real object (found by the ObjectFinder) in front of an unknown slab x >= 2.8 m.
struct SlabScene {
  World w;
  ObjectFinder finder;
  SlabScene() {
    fill(w.occupancy, Index3(19, 19, 5), Index3(21, 21, 7), map::VoxelState::kOccupied);
    for (int x = 19; x < 21; ++x)
      for (int y = 19; y < 21; ++y)
        for (int z = 5; z < 7; ++z) w.priorities.setPriority(Index3(x, y, z), 6.0f);
    fill(w.occupancy, Index3(28, 0, 0), w.occupancy.geometry().dims(), map::VoxelState::kUnknown);
    w.refresh();
    finder.update(w.priorities, w.occupancy, w.occupancy.geometry().indexBounds());
  }
};

TEST(ObjectViewpointPlanner, UpdateKeepsTheBestAdmissibleViewpointsFacingTheFrontier) {
  SlabScene s;
  const auto& objects = s.finder.objects();
  ASSERT_EQ(objects.size(), 1u);
  ASSERT_TRUE(objects[0].centroid_W().isApprox(Vec3(2.0, 2.0, 0.6)));
  ObjectViewpointPlanner p({}, CameraIntrinsics{}, kMount);
  const IndexBox all = s.w.occupancy.geometry().indexBounds();
  const auto vps = p.update(objects, all, s.w.occupancy, s.w.frontiers, s.w.diffusion);
  EXPECT_EQ(p.lastStats().objects, 1);
  EXPECT_EQ(p.lastStats().objects_inside, 1);
  EXPECT_EQ(p.lastStats().candidates, 24);

  // Reference: every admissible candidate scored with the public steps.
  std::vector<ObjectViewpoint> expected;
  for (ObjectViewpoint c : p.candidates(objects[0])) {
    if (!p.isAdmissible(s.w.occupancy, objects[0], c.position_W, c.yaw_rad)) continue;
    c.gain =
        p.gain(s.w.occupancy, s.w.frontiers, s.w.diffusion, objects[0], c.position_W, c.yaw_rad);
    if (c.gain > 40.0) expected.push_back(c);
  }
  std::stable_sort(expected.begin(), expected.end(),
                   [](const auto& a, const auto& b) { return a.gain > b.gain; });
  ASSERT_GE(expected.size(), 3u);  // the scene has enough viewpoints above 40
  const std::vector<ObjectViewpoint> all_expected = expected;
  expected.resize(3);
  ASSERT_EQ(vps.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(vps[k].candidate, expected[k].candidate);
    EXPECT_DOUBLE_EQ(vps[k].gain, expected[k].gain);
    EXPECT_EQ(vps[k].object, objects[0].id);
    // Facing the slab (+x): the viewpoints lie on the -x side of the object, on the outer ring.
    EXPECT_LT(vps[k].position_W.x(), 2.0);
    EXPECT_GE(vps[k].candidate, 12);
  }
  // The best looks straight at the slab through the object's sides.
  EXPECT_LT(angleDistance(vps[0].yaw_rad, 0.0), kPi / 2);

  // Outside the local bound: the list is kept from the last update.
  const IndexBox elsewhere{Index3(0, 0, 0), Index3(10, 10, 16)};
  const auto stale = p.update(objects, elsewhere, s.w.occupancy, s.w.frontiers, s.w.diffusion);
  EXPECT_EQ(p.lastStats().objects_inside, 0);
  ASSERT_EQ(stale.size(), 3u);
  EXPECT_EQ(stale[0].candidate, vps[0].candidate);
  // An object that no longer exists loses its list.
  EXPECT_TRUE(p.update({}, all, s.w.occupancy, s.w.frontiers, s.w.diffusion).empty());
  // A higher gain threshold keeps only the viewpoints strictly above it.
  ObjectViewpointConfig strict;
  strict.min_gain = all_expected[1].gain;
  const auto above = std::count_if(all_expected.begin(), all_expected.end(),
                                   [&](const auto& v) { return v.gain > strict.min_gain; });
  ObjectViewpointPlanner q(strict, CameraIntrinsics{}, kMount);
  EXPECT_EQ(q.update(objects, all, s.w.occupancy, s.w.frontiers, s.w.diffusion).size(),
            static_cast<std::size_t>(above));
}

TEST(ObjectViewpointPlanner, DuplicatesOfEarlierObjectsAreDropped) {
  World w;
  w.refresh();  // no unknown: no frontier, every gain is 0 (> -1)
  ObjectViewpointPlanner p(keepEverything(), CameraIntrinsics{}, kMount);
  const IndexBox all = w.occupancy.geometry().indexBounds();
  const SemanticObject a = centreObject(0);
  SemanticObject b = a;
  b.id = 1;
  b.box_W.min.y() += 0.2;  // every candidate of b is 0.2 m from a's, with the same yaw
  b.box_W.max.y() += 0.2;
  std::vector<SemanticObject> objects{a, b};
  auto vps = p.update(objects, all, w.occupancy, w.frontiers, w.diffusion);
  EXPECT_EQ(p.lastStats().admissible, 24);  // ring 1 of both
  EXPECT_EQ(p.lastStats().duplicates, 12);
  ASSERT_EQ(vps.size(), 12u);
  for (const auto& v : vps) EXPECT_EQ(v.object, 0);
  for (std::size_t k = 0; k < vps.size(); ++k)
    EXPECT_EQ(vps[k].candidate, 12 + static_cast<int>(k));
  // 1 m apart: nothing is dropped (the closest candidates face each other, yaws differ by pi).
  b.box_W.min.y() += 0.8;
  b.box_W.max.y() += 0.8;
  objects = {a, b};
  vps = p.update(objects, all, w.occupancy, w.frontiers, w.diffusion);
  EXPECT_EQ(p.lastStats().duplicates, 0);
  EXPECT_EQ(vps.size(), 24u);
  // Order: object list order (a first).
  EXPECT_EQ(vps.front().object, 0);
  EXPECT_EQ(vps.back().object, 1);
}

TEST(ObjectViewpointPlanner, UpdateRejectsBadObjectsAndGeometry) {
  World w;
  w.refresh();
  ObjectViewpointPlanner p({}, CameraIntrinsics{}, kMount);
  const IndexBox all = w.occupancy.geometry().indexBounds();
  SemanticObject o = centreObject(7);
  o.box_W.min.x() = std::numeric_limits<double>::quiet_NaN();
  std::vector<SemanticObject> objects{o};
  expectErrorNaming([&] { p.update(objects, all, w.occupancy, w.frontiers, w.diffusion); },
                    "object 7");
  objects[0] = centreObject(7);
  objects[0].priority = std::numeric_limits<double>::infinity();
  expectErrorNaming([&] { p.update(objects, all, w.occupancy, w.frontiers, w.diffusion); },
                    "object 7");
  const FrontierDiffusion other(DiffusionConfig{},
                                GridGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.1));
  objects[0] = centreObject(7);
  expectErrorNaming([&] { p.update(objects, all, w.occupancy, w.frontiers, other); },
                    "share their geometry");
  // Empty inputs are fine.
  EXPECT_TRUE(p.update({}, all, w.occupancy, w.frontiers, w.diffusion).empty());
  EXPECT_TRUE(p.update(objects, IndexBox{}, w.occupancy, w.frontiers, w.diffusion).empty());
}

}  // namespace
}  // namespace stem::gain
