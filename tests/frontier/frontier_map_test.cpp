#include "stem/frontier/frontier_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include "frontier/frontier_scenes.h"
#include "stem/core/error.h"
#include "stem/core/random.h"

namespace stem::frontier {
namespace {

using Cells = std::vector<VoxelAddress>;

/// Hand-built grid: 3 x 3 x 2 m map, exploration box = map, everything unknown.
map::OccupancyGrid smallGrid(const AlignedBox& explore = {Vec3(0, 0, 0), Vec3(3, 3, 2)}) {
  return map::OccupancyGrid(map::OccupancyConfig{}, AlignedBox{Vec3(0, 0, 0), Vec3(3, 3, 2)},
                            explore);
}

void fillBox(map::OccupancyGrid& grid, const Index3& lo, const Index3& hi, map::VoxelState state) {
  for (int x = lo.x(); x < hi.x(); ++x)
    for (int y = lo.y(); y < hi.y(); ++y)
      for (int z = lo.z(); z < hi.z(); ++z) grid.setState(Index3(x, y, z), state);
}

IndexBox boxOf(const Index3& lo, const Index3& hi) { return IndexBox{lo, hi}; }

FrontierConfig plainConfig() {
  FrontierConfig c;
  c.min_height_m = -10.0;
  c.downsample = false;
  c.split_threshold_m = 100.0;
  return c;
}

/// Slow reference: every frontier voxel of the exploration box by brute force.
std::set<VoxelAddress> referenceFrontier(const map::OccupancyGrid& grid, double min_height) {
  std::set<VoxelAddress> out;
  const GridGeometry& g = grid.geometry();
  for (VoxelAddress a = 0; a < g.numVoxels(); ++a) {
    const Index3 i = g.addressToIndex(a);
    if (!grid.inExplorationBox(i) || g.indexToPosition(i).z() < min_height) continue;
    if (grid.stateAt(a) != map::VoxelState::kFree) continue;
    bool frontier = false;
    for (int axis = 0; axis < 3; ++axis)
      for (int s : {-1, 1}) {
        Index3 n = i;
        n[axis] += s;
        if (g.contains(n) && grid.stateAt(g.indexToAddress(n)) == map::VoxelState::kUnknown)
          frontier = true;
      }
    if (frontier) out.insert(a);
  }
  return out;
}

/// Slow reference: 26-connected components of a voxel set (each sorted), sorted.
std::vector<Cells> referenceComponents(const GridGeometry& g, const std::set<VoxelAddress>& cells) {
  std::set<VoxelAddress> left = cells;
  std::vector<Cells> out;
  while (!left.empty()) {
    Cells comp{*left.begin()};
    left.erase(left.begin());
    for (std::size_t h = 0; h < comp.size(); ++h) {
      const Index3 i = g.addressToIndex(comp[h]);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const Index3 n(i.x() + dx, i.y() + dy, i.z() + dz);
            if (!g.contains(n)) continue;
            auto it = left.find(g.indexToAddress(n));
            if (it != left.end()) {
              comp.push_back(*it);
              left.erase(it);
            }
          }
    }
    std::sort(comp.begin(), comp.end());
    out.push_back(comp);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Cells> clusterVoxelSets(const FrontierMap& map) {
  std::vector<Cells> out;
  for (const FrontierCluster& k : map.clusters()) out.push_back(k.voxels);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Cells> componentsOfClusters(const FrontierMap& map) {
  std::map<std::int64_t, Cells> by_component;
  for (const FrontierCluster& k : map.clusters()) {
    Cells& c = by_component[k.component];
    c.insert(c.end(), k.voxels.begin(), k.voxels.end());
  }
  std::vector<Cells> out;
  for (auto& [id, c] : by_component) {
    std::sort(c.begin(), c.end());
    out.push_back(c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// ---------------------------------------------------------------------------------------------

TEST(FrontierDefinition, SurfaceOfAFreeCubeInUnknownSpace) {
  map::OccupancyGrid grid = smallGrid();
  fillBox(grid, Index3(10, 10, 5), Index3(15, 15, 10), map::VoxelState::kFree);
  FrontierMap map(plainConfig(), grid);
  map.update(grid, boxOf(Index3(10, 10, 5), Index3(15, 15, 10)));
  ASSERT_EQ(map.clusters().size(), 1u);
  EXPECT_EQ(map.clusters()[0].voxels.size(), 125u - 27u);  // the shell of the 5^3 cube
  for (int x = 10; x < 15; ++x)
    for (int y = 10; y < 15; ++y)
      for (int z = 5; z < 10; ++z) {
        const bool inner = x > 10 && x < 14 && y > 10 && y < 14 && z > 5 && z < 9;
        EXPECT_EQ(isFrontierVoxel(grid, Index3(x, y, z), -10.0), !inner);
        EXPECT_EQ(map.isFrontier(grid.geometry().indexToAddress(Index3(x, y, z))), !inner);
      }
  // An occupied or unknown voxel is never a frontier.
  EXPECT_FALSE(isFrontierVoxel(grid, Index3(9, 12, 7), -10.0));
  grid.setState(Index3(12, 12, 7), map::VoxelState::kOccupied);
  EXPECT_FALSE(isFrontierVoxel(grid, Index3(12, 12, 7), -10.0));
  EXPECT_FALSE(isFrontierVoxel(grid, Index3(-1, 0, 0), -10.0));
  const FrontierCluster& k = map.clusters()[0];
  EXPECT_NEAR(k.centroid_W.x(), 1.25, 1e-9);
  EXPECT_NEAR(k.centroid_W.z(), 0.75, 1e-9);
  EXPECT_TRUE(k.index_box.min == Index3(10, 10, 5) && k.index_box.max == Index3(15, 15, 10));
}

TEST(FrontierDefinition, OnlyFaceNeighboursCountAndOutOfMapIsNotUnknown) {
  map::OccupancyGrid grid = smallGrid();
  // Whole map free except one unknown voxel: only its 6 face neighbours are frontiers (the map
  // border is not unknown).
  fillBox(grid, Index3(0, 0, 0), grid.geometry().dims(), map::VoxelState::kFree);
  grid.setState(Index3(15, 15, 10), map::VoxelState::kUnknown);
  FrontierMap map(plainConfig(), grid);
  map.updateAll(grid);
  EXPECT_EQ(map.numFrontierVoxels(), 6);
  EXPECT_FALSE(isFrontierVoxel(grid, Index3(16, 16, 10), -10.0));  // edge neighbour
  EXPECT_TRUE(isFrontierVoxel(grid, Index3(16, 15, 10), -10.0));
  EXPECT_FALSE(isFrontierVoxel(grid, Index3(0, 0, 0), -10.0));  // map corner
}

TEST(FrontierDefinition, MinimumHeightAndExplorationBox) {
  map::OccupancyGrid grid = smallGrid(AlignedBox{Vec3(0.5, 0.5, 0), Vec3(2.5, 2.5, 2)});
  fillBox(grid, Index3(0, 0, 0), Index3(30, 30, 20), map::VoxelState::kFree);
  fillBox(grid, Index3(20, 0, 0), Index3(21, 30, 20),
          map::VoxelState::kUnknown);  // a wall at x = 2.0
  FrontierConfig config = plainConfig();
  config.min_height_m = 0.4;
  FrontierMap map(config, grid);
  map.updateAll(grid);
  // Frontier voxels: x = 19 and 21, y in the box [5, 25), z centre >= 0.4 -> z index >= 4.
  std::int64_t expected = 0;
  for (int x : {19, 21})
    for (int y = 5; y < 25; ++y)
      for (int z = 4; z < 20; ++z) {
        EXPECT_TRUE(map.isFrontier(grid.geometry().indexToAddress(Index3(x, y, z))));
        ++expected;
      }
  EXPECT_EQ(map.numFrontierVoxels(), expected);
  EXPECT_FALSE(isFrontierVoxel(grid, Index3(19, 10, 3), 0.4));  // centre z 0.35 < 0.4
  EXPECT_TRUE(isFrontierVoxel(grid, Index3(19, 10, 4), 0.4));
  EXPECT_FALSE(isFrontierVoxel(grid, Index3(19, 2, 10), 0.4));  // outside the box in y
}

TEST(FrontierClustering, FMinBoundary) {
  map::OccupancyGrid grid = smallGrid();
  fillBox(grid, Index3(10, 10, 5), Index3(15, 15, 10),
          map::VoxelState::kFree);  // 98 frontier voxels
  for (int f_min : {0, 1, 97, 98, 99}) {
    FrontierConfig config = plainConfig();
    config.min_cluster_size = f_min;
    FrontierMap map(config, grid);
    map.updateAll(grid);
    EXPECT_EQ(map.clusters().size(), f_min <= 98 ? 1u : 0u) << "F_min " << f_min;
    EXPECT_EQ(map.numFrontierVoxels(), 98);  // small components are still tracked
    EXPECT_EQ(map.clusterOf(grid.geometry().indexToAddress(Index3(10, 10, 5))),
              f_min <= 98 ? map.clusters()[0].id : kNoCluster);
  }
}

TEST(FrontierClustering, TwentySixConnectivity) {
  map::OccupancyGrid grid = smallGrid();
  // Two single free voxels touching by a corner only: one component of 2.
  grid.setState(Index3(5, 5, 5), map::VoxelState::kFree);
  grid.setState(Index3(6, 6, 6), map::VoxelState::kFree);
  grid.setState(Index3(20, 20, 5), map::VoxelState::kFree);  // separate
  FrontierMap map(plainConfig(), grid);
  map.updateAll(grid);
  ASSERT_EQ(map.clusters().size(), 2u);
  EXPECT_EQ(map.clusters()[0].voxels.size() + map.clusters()[1].voxels.size(), 3u);
  EXPECT_NE(map.clusters()[0].component, map.clusters()[1].component);
}

TEST(FrontierClustering, PcaSplitAlongTheMainHorizontalAxis) {
  for (const bool downsample : {false, true})
    for (const FrontierUpdate update : {FrontierUpdate::kLocal, FrontierUpdate::kExact}) {
      map::OccupancyGrid grid(map::OccupancyConfig{}, {Vec3(0, 0, 0), Vec3(8, 2, 2)},
                              {Vec3(0, 0, 0), Vec3(8, 2, 2)});
      fillBox(grid, Index3(5, 8, 8), Index3(75, 11, 11),
              map::VoxelState::kFree);  // a 7 m bar along x
      FrontierConfig config = plainConfig();
      config.split_threshold_m = 1.5;
      config.downsample = downsample;
      config.update = update;
      FrontierMap map(config, grid);
      map.updateAll(grid);
      ASSERT_GE(map.clusters().size(), 4u);
      std::set<std::int64_t> components;
      const GridGeometry& g = grid.geometry();
      std::set<VoxelAddress> all;
      for (const FrontierCluster& k : map.clusters()) {
        for (VoxelAddress v : k.coverage_cells) {
          const Vec3 p = g.indexToPosition(g.addressToIndex(v));
          EXPECT_LE((p - k.centroid_W).head<2>().norm(), 1.5 + 1e-9);
        }
        for (VoxelAddress v : k.voxels) EXPECT_TRUE(all.insert(v).second) << "pieces overlap";
        // Pieces are slabs across the bar: each spans the full y and z extent of the bar.
        EXPECT_EQ(k.index_box.min.y(), 8);
        EXPECT_EQ(k.index_box.max.y(), 11);
        components.insert(k.component);
      }
      // kExact: the pieces of one maximal component; kLocal: every piece is a component.
      EXPECT_EQ(components.size(), update == FrontierUpdate::kExact ? 1u : map.clusters().size());
      EXPECT_EQ(static_cast<std::int64_t>(all.size()), map.numFrontierVoxels());
      EXPECT_EQ(all, referenceFrontier(grid, -10.0));
    }
}

TEST(FrontierClustering, LocalUpdateWorkStaysNearTheUpdateRegion) {
  // A 20 m free bar has one long frontier sheet. Freeing a voxel at one end changes the frontier
  // there only: kExact re-grows the whole sheet, kLocal the pieces near the change.
  for (const FrontierUpdate update : {FrontierUpdate::kLocal, FrontierUpdate::kExact}) {
    map::OccupancyGrid grid(map::OccupancyConfig{}, {Vec3(0, 0, 0), Vec3(22, 2, 2)},
                            {Vec3(0, 0, 0), Vec3(22, 2, 2)});
    fillBox(grid, Index3(5, 8, 8), Index3(205, 11, 11), map::VoxelState::kFree);
    FrontierConfig config = plainConfig();
    config.split_threshold_m = 1.5;
    config.update = update;
    FrontierMap map(config, grid);
    map.updateAll(grid);
    const std::int64_t sheet = map.numFrontierVoxels();
    const Index3 changed(204, 11, 9);  // next to the bar's far end, above it
    grid.setState(changed, map::VoxelState::kFree);
    map.update(grid, IndexBox{changed, Index3(changed.array() + 1)});
    EXPECT_EQ(map.numFrontierVoxels(),
              static_cast<std::int64_t>(referenceFrontier(grid, -10.0).size()));
    if (update == FrontierUpdate::kExact) {
      EXPECT_GE(map.lastStats().grown_voxels, sheet);
    } else {
      EXPECT_GT(map.lastStats().grown_voxels, 0);
      EXPECT_LT(map.lastStats().grown_voxels, sheet / 4);
    }
  }
}

TEST(FrontierClustering, DownsamplingKeepsOneMemberPerLeaf) {
  map::OccupancyGrid grid = smallGrid();
  fillBox(grid, Index3(3, 3, 3), Index3(15, 15, 4), map::VoxelState::kFree);  // 1.2 x 1.2 m sheet
  FrontierConfig config = plainConfig();
  config.downsample = true;
  config.downsample_leaf_m = 0.3;
  FrontierMap map(config, grid);
  map.updateAll(grid);
  ASSERT_EQ(map.clusters().size(), 1u);
  const FrontierCluster& k = map.clusters()[0];
  EXPECT_EQ(k.voxels.size(), 144u);
  // Sheet x, y in [0.3, 1.5) = 4 x 4 bins of 0.3 m, one z bin.
  EXPECT_EQ(k.coverage_cells.size(), 16u);
  for (VoxelAddress v : k.coverage_cells) {
    EXPECT_TRUE(std::binary_search(k.voxels.begin(), k.voxels.end(), v));
  }
}

// ---------------------------------------------------------------------------------------------
// Visibility

TEST(FrontierVisibility, LevelFrustumMatchesTheCameraModel) {
  const CameraIntrinsics cam;
  Random rng(3);
  int inside = 0;
  for (int k = 0; k < 5000; ++k) {
    const Vec3 q(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0, 2));
    const double yaw = rng.uniform(-kPi, kPi);
    const Vec3 p = q + Vec3(rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-2, 2));
    const Transform T_W_C = Pose{q, yaw}.toTransform() * cameraMount(Vec3::Zero());
    const bool expected = cam.isInFrustum(T_W_C.inverse() * p);
    EXPECT_EQ(isInLevelFrustum(cam, q, yaw, p), expected);
    inside += expected;
  }
  EXPECT_GT(inside, 200);
}

TEST(FrontierVisibility, BlockedByWallsAndUnknownSpace) {
  map::OccupancyGrid grid = smallGrid();
  fillBox(grid, Index3(0, 0, 0), grid.geometry().dims(), map::VoxelState::kFree);
  const GridGeometry& g = grid.geometry();
  const Vec3 q(0.55, 1.55, 1.05);
  const Index3 target(25, 15, 10);  // 2 m ahead along +x
  const VoxelAddress a = g.indexToAddress(target);
  const CameraIntrinsics cam;
  EXPECT_TRUE(isVoxelVisible(grid, cam, q, 0.0, a));
  EXPECT_FALSE(isVoxelVisible(grid, cam, q, kPi, a));      // behind the camera
  EXPECT_FALSE(isVoxelVisible(grid, cam, q, kPi / 2, a));  // out of the side planes
  CameraIntrinsics short_cam = cam;
  short_cam.max_range_m = 1.5;
  EXPECT_FALSE(isVoxelVisible(grid, short_cam, q, 0.0, a));  // out of range
  // Unknown voxel on the line of sight.
  grid.setState(Index3(15, 15, 10), map::VoxelState::kUnknown);
  EXPECT_FALSE(isVoxelVisible(grid, cam, q, 0.0, a));
  grid.setState(Index3(15, 15, 10), map::VoxelState::kFree);
  EXPECT_TRUE(isVoxelVisible(grid, cam, q, 0.0, a));
  // A wall: occupied voxels (and their inflation) block.
  fillBox(grid, Index3(15, 12, 7), Index3(16, 19, 14), map::VoxelState::kOccupied);
  EXPECT_FALSE(isVoxelVisible(grid, cam, q, 0.0, a));
  // Inflated but free voxels also block (the ray passes x = 1.3 m, 0.2 m from the wall at 1.5 m).
  fillBox(grid, Index3(15, 12, 7), Index3(16, 19, 14), map::VoxelState::kFree);
  grid.setState(Index3(15, 17, 10), map::VoxelState::kOccupied);
  EXPECT_FALSE(isVoxelVisible(grid, cam, q, 0.0, a));
  std::vector<std::uint8_t> flags;
  const std::vector<VoxelAddress> voxels{a, g.indexToAddress(Index3(25, 5, 10)), -5};
  EXPECT_EQ(visibleVoxels(grid, cam, q, -0.35, voxels, flags), 1);
  EXPECT_EQ(flags, (std::vector<std::uint8_t>{0, 1, 0}));
}

// ---------------------------------------------------------------------------------------------
// Flights through the rubble room

class RubbleFlight : public ::testing::Test {
 protected:
  RubbleFlight()
      : scene_(test::makeRubbleRoom(6.0)),
        recorder_(scene_, test::smallCamera(120)),
        poses_(test::scriptedFlight({Vec3(1.0, 1.0, 0.9), Vec3(5.0, 1.2, 0.8), Vec3(4.8, 4.8, 1.0),
                                     Vec3(1.2, 5.0, 0.7), Vec3(2.8, 3.0, 0.9)},
                                    18)) {}
  sim::Scene scene_;
  test::FlightRecorder recorder_;
  std::vector<Pose> poses_;
};

TEST_F(RubbleFlight, IncrementalEqualsFullRecomputationAfterEveryFrame) {
  FrontierConfig config;  // defaults: down-sampling on, split 1.5 m, coverage yaw search
  config.camera = test::smallCamera(120);
  config.update = FrontierUpdate::kExact;
  FrontierMap incremental(config, recorder_.grid());
  std::set<ClusterId> live;
  ClusterId max_id = -1;
  int dissolved = 0;
  int revived = 0;
  std::size_t kept = 0;
  for (std::size_t f = 0; f < poses_.size(); ++f) {
    const IndexBox box = recorder_.integrate(poses_[f]);
    const map::OccupancyGrid& grid = recorder_.grid();
    incremental.update(grid, box);
    FrontierMap full(config, grid);
    full.updateAll(grid);

    // Same voxels, same clusters (up to ordering), same components.
    const std::set<VoxelAddress> ref = referenceFrontier(grid, config.min_height_m);
    EXPECT_EQ(incremental.numFrontierVoxels(), static_cast<std::int64_t>(ref.size())) << f;
    ASSERT_EQ(clusterVoxelSets(incremental), clusterVoxelSets(full)) << "frame " << f;
    EXPECT_EQ(componentsOfClusters(incremental), referenceComponents(grid.geometry(), ref)) << f;

    // Clusters created in this frame have exactly the viewpoints a full recomputation gives.
    std::map<Cells, const FrontierCluster*> by_voxels;
    for (const FrontierCluster& k : full.clusters()) by_voxels[k.voxels] = &k;
    for (ClusterId id : incremental.addedClusters()) {
      const FrontierCluster* a = incremental.find(id);
      ASSERT_NE(a, nullptr);
      const FrontierCluster* b = by_voxels.at(a->voxels);
      ASSERT_EQ(a->viewpoints.size(), b->viewpoints.size());
      for (std::size_t v = 0; v < a->viewpoints.size(); ++v) {
        EXPECT_EQ(a->viewpoints[v].position_W, b->viewpoints[v].position_W);
        EXPECT_EQ(a->viewpoints[v].yaw_rad, b->viewpoints[v].yaw_rad);
        EXPECT_EQ(a->viewpoints[v].covered, b->viewpoints[v].covered);
      }
      EXPECT_EQ(a->coverage_cells, b->coverage_cells);
      EXPECT_EQ(a->centroid_W, b->centroid_W);
    }

    // Stable ids: previous - removed + added = current; new ids are fresh.
    dissolved += incremental.lastStats().dissolved_components;
    revived += incremental.lastStats().clusters_kept;
    for (ClusterId id : incremental.removedClusters()) EXPECT_EQ(live.erase(id), 1u);
    kept += live.size();
    for (ClusterId id : incremental.addedClusters()) {
      EXPECT_GT(id, max_id);
      live.insert(id);
    }
    if (!incremental.addedClusters().empty()) max_id = incremental.addedClusters().back();
    std::set<ClusterId> current;
    for (const FrontierCluster& k : incremental.clusters()) current.insert(k.id);
    EXPECT_EQ(current, live);
    EXPECT_LT(incremental.lastStats().scanned_voxels, grid.geometry().numVoxels() / 2);
  }
  EXPECT_GT(incremental.clusters().size(), 3u);
  EXPECT_GT(incremental.numActiveClusters(), 0);
  EXPECT_GT(dissolved, 5);  // the flight exercises invalidation and re-growth
  EXPECT_GT(kept, 10u);     // ... and clusters surviving unchanged across frames
  EXPECT_GT(revived, 0);    // ... including unchanged pieces of re-grown components
}

TEST_F(RubbleFlight, LocalUpdateKeepsTheFrontierVoxelsExactAndThePiecesSmall) {
  FrontierConfig config;  // defaults: the local update
  config.camera = test::smallCamera(120);
  ASSERT_EQ(config.update, FrontierUpdate::kLocal);
  FrontierMap map(config, recorder_.grid());
  int dissolved = 0;
  for (std::size_t f = 0; f < poses_.size(); ++f) {
    const IndexBox box = recorder_.integrate(poses_[f]);
    const map::OccupancyGrid& grid = recorder_.grid();
    map.update(grid, box);
    dissolved += map.lastStats().dissolved_components;
    const std::set<VoxelAddress> ref = referenceFrontier(grid, config.min_height_m);
    ASSERT_EQ(map.numFrontierVoxels(), static_cast<std::int64_t>(ref.size())) << "frame " << f;
    for (VoxelAddress v : ref) ASSERT_TRUE(map.isFrontier(v)) << "frame " << f;
    std::set<VoxelAddress> in_clusters;
    const GridGeometry& g = grid.geometry();
    for (const FrontierCluster& k : map.clusters()) {
      for (VoxelAddress v : k.voxels) {
        ASSERT_TRUE(ref.count(v) == 1) << "frame " << f;
        ASSERT_TRUE(in_clusters.insert(v).second) << "clusters overlap, frame " << f;
        ASSERT_EQ(map.clusterOf(v), k.id);
      }
      for (VoxelAddress v : k.coverage_cells) {
        const Vec3 p = g.indexToPosition(g.addressToIndex(v));
        EXPECT_LE((p - k.centroid_W).head<2>().norm(), config.split_threshold_m + 1e-9);
      }
    }
  }
  EXPECT_GT(dissolved, 5);  // the flight exercises invalidation and re-growth
}

TEST_F(RubbleFlight, ViewpointsSatisfyTheConstraints) {
  FrontierConfig config;
  config.camera = test::smallCamera(120);
  FrontierMap map(config, recorder_.grid());
  for (std::size_t f = 0; f < 8; ++f) map.update(recorder_.grid(), recorder_.integrate(poses_[f]));
  // Fresh sampling on the final map (viewpoints of old clusters are as of their creation).
  FrontierMap fresh(config, recorder_.grid());
  fresh.updateAll(recorder_.grid());
  const map::OccupancyGrid& grid = recorder_.grid();
  const GridGeometry& g = grid.geometry();
  const int n = static_cast<int>(std::floor(config.viewpoint_clearance_m / g.resolution() + 1e-9));
  const int nz =
      static_cast<int>(std::floor(config.viewpoint_clearance_z_m / g.resolution() + 1e-9));
  ASSERT_EQ(nz, 2);  // the vehicle radius (0.2 m), not FUEL's single voxel
  int viewpoints = 0;
  std::set<ViewpointId> ids;
  for (const FrontierCluster& k : fresh.clusters()) {
    EXPECT_LE(static_cast<int>(k.viewpoints.size()), config.max_viewpoints_per_cluster);
    for (std::size_t v = 0; v < k.viewpoints.size(); ++v) {
      const Viewpoint& vp = k.viewpoints[v];
      ++viewpoints;
      EXPECT_TRUE(ids.insert(vp.id).second);
      EXPECT_TRUE(grid.explorationBox().contains(vp.position_W));
      EXPECT_EQ(grid.state(vp.position_W), map::VoxelState::kFree);
      EXPECT_FALSE(grid.isInflatedOccupied(vp.position_W));
      const Index3 c = g.positionToIndex(vp.position_W);
      for (int dx = -n; dx <= n; ++dx)
        for (int dy = -n; dy <= n; ++dy)
          for (int dz = -nz; dz <= nz; ++dz)
            EXPECT_EQ(grid.state(Index3(c.x() + dx, c.y() + dy, c.z() + dz)),
                      map::VoxelState::kFree);
      const double r = (vp.position_W - k.centroid_W).head<2>().norm();
      EXPECT_GE(r, config.viewpoint_min_radius_m - 1e-9);
      EXPECT_LE(r, config.viewpoint_max_radius_m + 1e-9);
      // At the centroid's height, or moved by whole voxels within the height search.
      const double dz = (vp.position_W.z() - k.centroid_W.z()) / g.resolution();
      EXPECT_NEAR(dz, std::round(dz), 1e-9);
      EXPECT_LE(std::abs(dz), config.viewpoint_height_search_m / g.resolution() + 1e-9);
      EXPECT_GE(vp.coverage(), config.min_coverage);
      if (v > 0) {
        EXPECT_LE(vp.coverage(), k.viewpoints[v - 1].coverage());
      }
      // Coverage = exactly the coverage cells the public visibility function accepts.
      std::vector<std::uint8_t> flags;
      const int count =
          visibleVoxels(grid, config.camera, vp.position_W, vp.yaw_rad, k.coverage_cells, flags);
      EXPECT_EQ(count, vp.coverage());
      for (std::size_t c2 = 0; c2 < flags.size(); ++c2) {
        EXPECT_EQ(flags[c2] == 1,
                  std::binary_search(vp.covered.begin(), vp.covered.end(), k.coverage_cells[c2]));
      }
    }
  }
  EXPECT_GT(viewpoints, 10);
}

TEST_F(RubbleFlight, YawSearchNeverCoversFewerCellsThanMeanBearing) {
  for (std::size_t f = 0; f < 6; ++f) recorder_.integrate(poses_[f]);
  const map::OccupancyGrid& grid = recorder_.grid();
  FrontierConfig search;
  search.camera = test::smallCamera(120);
  search.min_coverage = 1;
  search.max_viewpoints_per_cluster = 1000;
  FrontierConfig mean = search;
  mean.yaw_rule = YawRule::kMeanBearing;
  FrontierMap a(search, grid);
  FrontierMap b(mean, grid);
  a.updateAll(grid);
  b.updateAll(grid);
  ASSERT_EQ(clusterVoxelSets(a), clusterVoxelSets(b));
  int compared = 0;
  int strictly_better = 0;
  for (std::size_t k = 0; k < a.clusters().size(); ++k) {
    std::map<std::pair<double, double>, int> by_position;
    for (const Viewpoint& vp : a.clusters()[k].viewpoints) {
      by_position[{vp.position_W.x(), vp.position_W.y()}] = vp.coverage();
    }
    for (const Viewpoint& vp : b.clusters()[k].viewpoints) {
      auto it = by_position.find({vp.position_W.x(), vp.position_W.y()});
      ASSERT_NE(it, by_position.end()) << "a mean-bearing viewpoint the search dropped";
      EXPECT_GE(it->second, vp.coverage());
      ++compared;
      strictly_better += it->second > vp.coverage();
    }
  }
  EXPECT_GT(compared, 20);
  EXPECT_GT(strictly_better, 0);
}

TEST_F(RubbleFlight, YawSearchCountEqualsTheBestOfEveryYawTestedOnEveryCell) {
  // Differential: the sampler tests each cell against a window of yaws around its bearing, skips
  // cells no yaw can see and stops at a blocked ray; the slow reference tests every cell at every
  // candidate yaw with the public visibility function. Their best counts must agree.
  for (std::size_t f = 0; f < 6; ++f) recorder_.integrate(poses_[f]);
  const map::OccupancyGrid& grid = recorder_.grid();
  const GridGeometry& g = grid.geometry();
  FrontierConfig config;
  config.camera = test::smallCamera(120);
  config.downsample = false;  // every voxel is a coverage cell (fuel-complete's definition)
  config.min_coverage = 1;
  config.max_viewpoints_per_cluster = 1000;
  FrontierMap map(config, grid);
  map.updateAll(grid);
  const int n_yaw = static_cast<int>(std::ceil(2.0 * kPi / config.yaw_search_step_rad - 1e-9));
  int compared = 0;
  std::vector<std::uint8_t> flags;
  for (const FrontierCluster& k : map.clusters()) {
    std::vector<Vec3> points;
    for (VoxelAddress v : k.coverage_cells)
      points.push_back(g.indexToPosition(g.addressToIndex(v)));
    for (const Viewpoint& vp : k.viewpoints) {
      int best = visibleVoxels(grid, config.camera, vp.position_W,
                               meanBearingYaw(vp.position_W, points), k.coverage_cells, flags);
      for (int y = 0; y < n_yaw; ++y) {
        const double yaw = -kPi + y * config.yaw_search_step_rad;
        best = std::max(
            best, visibleVoxels(grid, config.camera, vp.position_W, yaw, k.coverage_cells, flags));
      }
      EXPECT_EQ(vp.coverage(), best);
      ++compared;
    }
  }
  EXPECT_GT(compared, 50);
}

TEST_F(RubbleFlight, DormantClustersAndResampling) {
  for (std::size_t f = 0; f < 4; ++f) recorder_.integrate(poses_[f]);
  const map::OccupancyGrid& grid = recorder_.grid();
  FrontierConfig config;
  config.camera = test::smallCamera(120);
  config.min_coverage = 100000;  // nothing can be covered that much
  FrontierMap map(config, grid);
  map.updateAll(grid);
  ASSERT_FALSE(map.clusters().empty());
  for (const FrontierCluster& k : map.clusters()) EXPECT_TRUE(k.dormant());
  EXPECT_EQ(map.numActiveClusters(), 0);
  const ClusterId first = map.clusters()[0].id;
  const Cells voxels = map.clusters()[0].voxels;
  const std::vector<ClusterId> ids{first};
  map.resampleViewpoints(grid, ids);
  EXPECT_EQ(map.find(first), nullptr);
  ASSERT_EQ(map.addedClusters().size(), 1u);
  EXPECT_EQ(map.removedClusters(), ids);
  EXPECT_EQ(map.find(map.addedClusters()[0])->voxels, voxels);
  EXPECT_EQ(map.clusterOf(voxels[0]), map.addedClusters()[0]);
  EXPECT_THROW(map.resampleViewpoints(grid, ids), Error);
}

// ---------------------------------------------------------------------------------------------
// Bad input

TEST(FrontierBadInput, EmptyMapAndEmptyBoxes) {
  map::OccupancyGrid grid = smallGrid();
  FrontierMap map(FrontierConfig{}, grid);
  map.updateAll(grid);  // everything unknown: no frontier
  EXPECT_TRUE(map.clusters().empty());
  EXPECT_EQ(map.numFrontierVoxels(), 0);
  map.update(grid, IndexBox{});                                                 // empty box
  map.update(grid, IndexBox{Index3(-100, -100, -100), Index3(-50, -50, -50)});  // outside
  EXPECT_TRUE(map.addedClusters().empty());
  EXPECT_EQ(map.clusterOf(-1), kNoCluster);
  EXPECT_EQ(map.clusterOf(1 << 30), kNoCluster);
  EXPECT_FALSE(map.isFrontier(-3));
}

TEST(FrontierViewpoints, TheBodyIsClearOfUnknownVerticallyAndLowCandidatesAreLifted) {
  // A free map with an unknown floor layer at z index 3 (0.3-0.4 m): a candidate at voxel
  // height 5 has unknown 2 voxels below, which FUEL's 1-voxel probe accepts and the vehicle
  // radius (0.21 m, 2 voxels) does not; the height search lifts it by one voxel.
  map::OccupancyGrid grid = smallGrid();
  fillBox(grid, Index3(0, 0, 0), grid.geometry().dims(), map::VoxelState::kFree);
  fillBox(grid, Index3(0, 0, 3), Index3(30, 30, 4), map::VoxelState::kUnknown);
  const Vec3 low = grid.geometry().indexToPosition(Index3(15, 15, 5));
  FrontierConfig fuel = plainConfig();
  fuel.viewpoint_clearance_z_m = 0.1;
  fuel.viewpoint_height_search_m = 0.0;
  EXPECT_TRUE(FrontierMap(fuel, grid).isAdmissibleViewpoint(grid, low));
  FrontierConfig strict = plainConfig();
  strict.viewpoint_height_search_m = 0.0;
  const FrontierMap strict_map(strict, grid);
  EXPECT_FALSE(strict_map.isAdmissibleViewpoint(grid, low));
  EXPECT_FALSE(strict_map.admissibleNear(grid, low).has_value());
  const FrontierMap lifting(plainConfig(), grid);  // the defaults: clearance and search 0.2 m
  const std::optional<Vec3> lifted = lifting.admissibleNear(grid, low);
  ASSERT_TRUE(lifted.has_value());
  EXPECT_EQ(grid.geometry().positionToIndex(*lifted), Index3(15, 15, 6));
  // A candidate that passes stays where it is; one beyond the search range has no position.
  const Vec3 clear = grid.geometry().indexToPosition(Index3(15, 15, 8));
  EXPECT_EQ(lifting.admissibleNear(grid, clear), std::optional<Vec3>(clear));
  fillBox(grid, Index3(0, 0, 4), Index3(30, 30, 9), map::VoxelState::kUnknown);
  EXPECT_FALSE(lifting.admissibleNear(grid, grid.geometry().indexToPosition(Index3(15, 15, 6))));
}

TEST(FrontierBadInput, GridOfAnotherGeometryThrows) {
  map::OccupancyGrid grid = smallGrid();
  FrontierMap map(FrontierConfig{}, grid);
  map::OccupancyGrid other(map::OccupancyConfig{}, {Vec3(0, 0, 0), Vec3(2, 2, 2)},
                           {Vec3(0, 0, 0), Vec3(2, 2, 2)});
  EXPECT_THROW(map.updateAll(other), Error);
}

TEST(FrontierBadInput, ConfigValidationNamesTheField) {
  auto expectField = [](FrontierConfig c, const std::string& field) {
    try {
      c.validate();
      ADD_FAILURE() << "no error for " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  FrontierConfig c;
  c.min_cluster_size = -1;
  expectField(c, "FrontierConfig.min_cluster_size");
  c = {};
  c.split_threshold_m = 0;
  expectField(c, "FrontierConfig.split_threshold_m");
  c = {};
  c.viewpoint_max_radius_m = 0.1;
  expectField(c, "FrontierConfig.viewpoint_max_radius_m");
  c = {};
  c.viewpoint_clearance_z_m = -0.1;
  expectField(c, "FrontierConfig.viewpoint_clearance_z_m");
  c = {};
  c.viewpoint_height_search_m = -0.1;
  expectField(c, "FrontierConfig.viewpoint_height_search_m");
  c = {};
  c.min_coverage = 0;
  expectField(c, "FrontierConfig.min_coverage");
  c = {};
  c.yaw_search_step_rad = 0;
  expectField(c, "FrontierConfig.yaw_search_step_rad");
  c = {};
  c.downsample_leaf_m = std::nan("");
  expectField(c, "FrontierConfig.downsample_leaf_m");
  c = {};
  c.camera.fx = 0;
  expectField(c, "CameraIntrinsics.fx");
  EXPECT_NO_THROW(FrontierConfig::fuel().validate());
  map::OccupancyGrid grid = smallGrid();
  c = {};
  c.viewpoint_angle_step_rad = -1;
  EXPECT_THROW(FrontierMap(c, grid), Error);
  EXPECT_EQ(parseYawRule("mean_bearing"), YawRule::kMeanBearing);
  EXPECT_EQ(parseYawRule(toString(YawRule::kCoverageSearch)), YawRule::kCoverageSearch);
  EXPECT_THROW(parseYawRule("max"), Error);
}

}  // namespace
}  // namespace stem::frontier
