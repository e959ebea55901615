#include "stem/gain/semantic_gain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "gain_test_util.h"
#include "stem/core/error.h"
#include "stem/core/random.h"
#include "stem/frontier/frontier_map.h"
#include "stem/gain/viewpoint_evaluator.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/priority_grid.h"

namespace stem::gain {
namespace {

using frontier::FrontierCluster;
using frontier::FrontierConfig;
using frontier::FrontierMap;

void fillBox(map::OccupancyGrid& grid, const Index3& lo, const Index3& hi, map::VoxelState state) {
  for (int x = lo.x(); x < hi.x(); ++x)
    for (int y = lo.y(); y < hi.y(); ++y)
      for (int z = lo.z(); z < hi.z(); ++z) grid.setState(Index3(x, y, z), state);
}

using test::expectErrorNaming;

// ---------------------------------------------------------------------------------------------
// ViewpointEvaluator

TEST(ViewpointEvaluatorConfig, DefaultsAndBadInput) {
  const ViewpointEvaluatorConfig c;
  EXPECT_DOUBLE_EQ(c.gamma, 4.0);
  EXPECT_DOUBLE_EQ(c.min_gain, 10.0);
  ViewpointEvaluatorConfig bad;
  bad.gamma = -0.5;
  expectErrorNaming([&] { bad.validate(); }, "ViewpointEvaluatorConfig.gamma");
  expectErrorNaming([&] { ViewpointEvaluator e(bad); }, "ViewpointEvaluatorConfig.gamma");
  bad.gamma = std::numeric_limits<double>::infinity();
  expectErrorNaming([&] { bad.validate(); }, "ViewpointEvaluatorConfig.gamma");
  bad = {};
  bad.min_gain = -1.0;
  expectErrorNaming([&] { bad.validate(); }, "ViewpointEvaluatorConfig.min_gain");
  bad.min_gain = std::nan("");
  expectErrorNaming([&] { bad.validate(); }, "ViewpointEvaluatorConfig.min_gain");
}

TEST(ViewpointEvaluator, TransferFunction) {
  const ViewpointEvaluator e({});
  EXPECT_EQ(e.transfer(1.0), 1.0);
  EXPECT_EQ(e.transfer(0.5), 1.0);  // max(., 1)
  EXPECT_NEAR(e.transfer(2.0), std::exp(4.0), 1e-9);
  // D = p_max = 8: exp(28) ~ 1.45e12, far beyond 32-bit integers, exact in double.
  EXPECT_NEAR(e.transfer(8.0) / std::exp(28.0), 1.0, 1e-15);
  EXPECT_GT(e.transfer(8.0), 1.4e12);
  double last = 0.0;
  for (double d = 0.0; d <= 8.0; d += 0.01) {
    EXPECT_GE(e.transfer(d), last);
    last = e.transfer(d);
  }
  ViewpointEvaluatorConfig flat;
  flat.gamma = 0.0;
  const ViewpointEvaluator e0(flat);
  for (double d : {1.0, 3.3, 8.0}) EXPECT_EQ(e0.transfer(d), 1.0);
}

/// With a window of 1 voxel, D(f) = P(f) for observed voxels and 1 otherwise: D can be set
/// directly.
struct DirectD {
  GridGeometry g{AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.1};
  map::PriorityGrid priorities{map::PriorityConfig{}, g};
  FrontierDiffusion diffusion{[] {
                                DiffusionConfig c;
                                c.window = 1;
                                c.change_tolerance = 0.0;
                                return c;
                              }(),
                              g};
  std::vector<VoxelAddress> all;
  DirectD() {
    for (VoxelAddress a = 0; a < g.numVoxels(); ++a) all.push_back(a);
  }
  void set(VoxelAddress a, double d) {
    priorities.setPriority(g.addressToIndex(a), static_cast<float>(d));
    diffusion.diffuse(priorities, all);
  }
};

TEST(ViewpointEvaluator, GammaZeroGivesTheVisibleCountExactly) {
  DirectD s;
  Random rng(3);
  for (VoxelAddress a : s.all) {
    if (rng.bernoulli(0.3)) s.priorities.setPriority(s.g.addressToIndex(a), rng.uniform(1.0, 8.0));
  }
  s.diffusion.diffuse(s.priorities, s.all);
  ViewpointEvaluatorConfig c;
  c.gamma = 0.0;
  const ViewpointEvaluator e(c);
  for (int n : {0, 1, 7, 313}) {
    const std::vector<VoxelAddress> visible(s.all.begin(), s.all.begin() + n);
    EXPECT_EQ(e.gain(visible, s.diffusion), static_cast<double>(n));
  }
  // And with gamma > 0 the semantic voxels weigh more than one each.
  const ViewpointEvaluator e4({});
  const std::vector<VoxelAddress> visible(s.all.begin(), s.all.begin() + 313);
  EXPECT_GT(e4.gain(visible, s.diffusion), 313.0);
}

TEST(ViewpointEvaluator, RaisingDOfOneVisibleVoxelNeverLowersTheGain) {
  DirectD s;
  Random rng(11);
  const ViewpointEvaluator e({});
  std::vector<VoxelAddress> visible;
  for (int k = 0; k < 40; ++k) visible.push_back(s.all[static_cast<std::size_t>(k * 17)]);
  for (VoxelAddress a : visible) {
    if (rng.bernoulli(0.5)) s.priorities.setPriority(s.g.addressToIndex(a), rng.uniform(1.0, 8.0));
  }
  s.diffusion.diffuse(s.priorities, s.all);
  double gain = e.gain(visible, s.diffusion);
  for (int trial = 0; trial < 200; ++trial) {
    const VoxelAddress a = visible[static_cast<std::size_t>(rng.uniformInt(0, 39))];
    const double d = s.diffusion.value(a);
    const double raised = std::min(8.0, d + rng.uniform(0.0, 1.0));
    s.set(a, raised);
    const double next = e.gain(visible, s.diffusion);
    EXPECT_GE(next, gain) << "trial " << trial;
    if (raised > d + 1e-6) {
      EXPECT_GT(next, gain);  // strictly, since gamma > 0 and D > 1
    }
    gain = next;
  }
}

// ---------------------------------------------------------------------------------------------
// Wall test: diffusion is spatial, visibility is not.

TEST(SemanticGain, WallDoesNotStopDiffusionButHidesTheFrontier) {
  map::OccupancyConfig oc;
  oc.inflation_radius_m = 0.0;  // frontier voxels next to the wall must be visible at all
  oc.inflation_margin_voxels = 0;
  const AlignedBox map{Vec3(0, 0, 0), Vec3(4, 4, 0.6)};
  map::OccupancyGrid grid(oc, map, map);
  const GridGeometry& g = grid.geometry();
  fillBox(grid, Index3(0, 0, 0), g.dims(), map::VoxelState::kFree);
  fillBox(grid, Index3(20, 0, 0), Index3(21, 40, 6),
          map::VoxelState::kOccupied);  // wall x = 2.0-2.1 m
  const Index3 object(19, 20, 2);
  grid.setState(object, map::VoxelState::kOccupied);
  grid.setState(Index3(22, 20, 2), map::VoxelState::kUnknown);  // unknown pocket behind the wall
  const Index3 f(21, 20, 2);  // frontier voxel: free, pocket as face neighbour
  ASSERT_TRUE(frontier::isFrontierVoxel(grid, f, -1.0));
  map::PriorityGrid priorities({}, g);
  priorities.setPriority(object, 8.0f);

  FrontierDiffusion diffusion({}, g);
  const VoxelAddress fa = g.indexToAddress(f);
  const std::vector<VoxelAddress> frontier_voxels{fa};
  diffusion.diffuse(priorities, frontier_voxels);
  EXPECT_NEAR(diffusion.value(fa), 8.0, 1e-6);  // the only observed voxel of the window: 8

  // Viewpoint A on the object's side looks at f through the wall; B beside f looks along the free
  // column x = 21.
  const FrontierConfig fc;
  const Vec3 a_W(1.05, 2.05, 0.25);
  const Vec3 b_W(2.15, 3.05, 0.25);
  EXPECT_FALSE(frontier::isVoxelVisible(grid, fc.camera, a_W, 0.0, fa));
  EXPECT_TRUE(frontier::isVoxelVisible(grid, fc.camera, b_W, -kPi / 2, fa));
  const ViewpointEvaluator e({});
  std::vector<std::uint8_t> flags;
  std::vector<VoxelAddress> seen;
  for (const auto& [p, yaw] : {std::pair{a_W, 0.0}, std::pair{b_W, -kPi / 2}}) {
    frontier::visibleVoxels(grid, fc.camera, p, yaw, frontier_voxels, flags);
    seen.clear();
    for (std::size_t k = 0; k < flags.size(); ++k)
      if (flags[k]) seen.push_back(frontier_voxels[k]);
    const double gain = e.gain(seen, diffusion);
    if (p == a_W) {
      EXPECT_EQ(gain, 0.0);
    } else {
      EXPECT_NEAR(gain, std::exp(28.0), 1e-3 * std::exp(28.0));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// SemanticGain on a frontier map: known free slab x < 2 m, unknown beyond, so the frontier is the
// plane x = 1.9-2.0 m, split into several clusters along y.

struct Scene {
  static constexpr double kHeight = 1.2;
  AlignedBox map{Vec3(0, 0, 0), Vec3(4, 6, kHeight)};
  map::OccupancyGrid grid{map::OccupancyConfig{}, map, map};
  const GridGeometry& g = grid.geometry();
  map::PriorityGrid priorities{map::PriorityConfig{}, g};
  FrontierConfig fc = [] {
    FrontierConfig c;
    c.min_coverage = 1;  // leave I_min to the semantic gain
    c.min_height_m = 0.0;
    return c;
  }();
  FrontierMap frontiers{fc, grid};

  Scene() {
    fillBox(grid, Index3(0, 0, 0), Index3(20, g.dims().y(), g.dims().z()), map::VoxelState::kFree);
    frontiers.updateAll(grid);
  }
  /// An object (occupied voxels of priority p) just in front of the frontier around y_m.
  void addObject(double y_m, float p) {
    const int y0 = g.positionToIndex(Vec3(0, y_m, 0)).y();
    for (int y = y0; y < y0 + 3; ++y)
      for (int z = 4; z < 7; ++z) {
        const Index3 i(17, y, z);
        priorities.setPriority(i, p);
      }
  }
};

TEST(GainConfig, ValidatesNamingTheSubConfig) {
  EXPECT_NO_THROW(GainConfig{}.validate());
  GainConfig c;
  c.diffusion.window = 4;
  expectErrorNaming([&] { c.validate(); }, "DiffusionConfig.window");
  const GridGeometry g(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.1);
  expectErrorNaming([&] { SemanticGain s(c, g); }, "GainConfig");
  c = {};
  c.evaluator.gamma = -1.0;
  expectErrorNaming([&] { SemanticGain s(c, g); }, "ViewpointEvaluatorConfig.gamma");
  c = {};
  c.diffusion.p_max = 0.0;
  expectErrorNaming([&] { SemanticGain s(c, g); }, "DiffusionConfig.p_max");
  c = {};
  c.diffusion.sigma_voxels = 0.0;
  expectErrorNaming([&] { SemanticGain s(c, g); }, "DiffusionConfig.sigma_voxels");
}

TEST(SemanticGain, BadInputThrows) {
  Scene s;
  SemanticGain gain({}, s.g);
  expectErrorNaming([&] { gain.update(s.priorities, s.grid, s.frontiers, Vec3(NAN, 0, 0)); },
                    "robot_position_W");
  const GridGeometry other(AlignedBox{Vec3(0, 0, 0), Vec3(1, 1, 1)}, 0.1);
  map::PriorityGrid other_priorities({}, other);
  expectErrorNaming([&] { gain.update(other_priorities, s.grid, s.frontiers, Vec3(1, 1, 1)); },
                    "geometry");
}

TEST(SemanticGain, GammaZeroNodesWeighTheirVisibleCount) {
  Scene s;
  s.addObject(2.0, 8.0f);
  GainConfig c;
  c.evaluator.gamma = 0.0;
  c.evaluator.min_gain = 0.0;
  SemanticGain gain(c, s.g);
  const auto& nodes = gain.update(s.priorities, s.grid, s.frontiers, Vec3(1.0, 3.0, 0.6));
  ASSERT_GE(s.frontiers.clusters().size(), 2u);
  ASSERT_EQ(nodes.size(), static_cast<std::size_t>(s.frontiers.numActiveClusters()));
  for (const PlannerNode& n : nodes) {
    const FrontierCluster* cluster = s.frontiers.find(n.cluster);
    ASSERT_NE(cluster, nullptr);
    // Best gain = best coverage = the frontier map's first viewpoint.
    EXPECT_EQ(n.gain, static_cast<double>(cluster->viewpoints.front().coverage()));
    EXPECT_EQ(n.gain, static_cast<double>(n.visible));
  }
}

TEST(SemanticGain, OneNodePerClusterBestViewpointAndNoDoubleCounting) {
  Scene s;
  s.addObject(2.0, 6.0f);
  SemanticGain gain({}, s.g);
  const auto& nodes = gain.update(s.priorities, s.grid, s.frontiers, Vec3(1.0, 3.0, 0.6));
  ASSERT_GE(nodes.size(), 2u);
  std::set<frontier::ClusterId> ids;
  double total_phi = 0.0;  // sum of Phi over every coverage cell of every cluster
  for (const FrontierCluster& cluster : s.frontiers.clusters()) {
    for (VoxelAddress a : cluster.coverage_cells)
      total_phi += gain.evaluator().transfer(gain.diffusion().value(a));
  }
  double node_sum = 0.0;
  frontier::ClusterId last = -1;
  for (const PlannerNode& n : nodes) {
    EXPECT_TRUE(ids.insert(n.cluster).second) << "two nodes for cluster " << n.cluster;
    EXPECT_GT(n.cluster, last);  // ascending ids
    last = n.cluster;
    const ClusterGains* g = gain.clusterGains(n.cluster);
    ASSERT_NE(g, nullptr);
    const FrontierCluster* cluster = s.frontiers.find(n.cluster);
    ASSERT_EQ(g->gains.size(), cluster->viewpoints.size());
    for (std::size_t k = 0; k < g->gains.size(); ++k) {
      EXPECT_LE(g->gains[k], n.gain);  // the node is the best viewpoint
      // I(nu) recomputed independently from the covered cells.
      double expected = 0.0;
      for (VoxelAddress a : cluster->viewpoints[k].covered)
        expected += gain.evaluator().transfer(gain.diffusion().value(a));
      EXPECT_DOUBLE_EQ(g->gains[k], expected);
    }
    EXPECT_GE(n.gain, 10.0);  // I_min
    EXPECT_EQ(cluster->viewpoints[static_cast<std::size_t>(g->best)].id, n.viewpoint);
    node_sum += n.gain;
  }
  EXPECT_LE(node_sum, total_phi * (1 + 1e-12));
  // The object raises the gain of the cluster in front of it above plain coverage.
  bool semantic = false;
  for (const PlannerNode& n : nodes) semantic = semantic || n.gain > 100.0 * n.visible;
  EXPECT_TRUE(semantic);
}

TEST(SemanticGain, MinGainFiltersNodes) {
  Scene s;
  GainConfig c;
  c.evaluator.min_gain = 1e9;  // no priorities: gains are coverage counts, far below
  SemanticGain gain(c, s.g);
  EXPECT_TRUE(gain.update(s.priorities, s.grid, s.frontiers, Vec3(1.0, 3.0, 0.6)).empty());
  s.addObject(2.0, 8.0f);  // exp(28) per hot cell passes 1e9
  const auto& nodes = gain.update(s.priorities, s.grid, s.frontiers, Vec3(1.0, 3.0, 0.6));
  ASSERT_FALSE(nodes.empty());
  for (const PlannerNode& n : nodes) EXPECT_GE(n.gain, 1e9);
}

TEST(SemanticGain, GainsAreRecomputedWhenPrioritiesChangeInTheLocalRegion) {
  Scene s;
  GainConfig c;
  c.evaluator.min_gain = 0.0;
  c.diffusion.local_half_extent_m = Vec3(1.0, 1.0, 1.0);
  SemanticGain gain(c, s.g);
  const Vec3 near_W(1.5, 2.0, 0.6);
  const Vec3 far_W(0.3, 5.5, 0.6);  // the object's frontier is outside this local region
  gain.update(s.priorities, s.grid, s.frontiers, near_W);
  std::vector<PlannerNode> before = gain.nodes();
  EXPECT_EQ(gain.lastStats().clusters_new, static_cast<int>(s.frontiers.clusters().size()));

  // Nothing changed: no re-evaluation, same nodes.
  gain.update(s.priorities, s.grid, s.frontiers, near_W);
  EXPECT_EQ(gain.lastStats().clusters_new, 0);
  EXPECT_EQ(gain.lastStats().clusters_reevaluated, 0);
  ASSERT_EQ(gain.nodes().size(), before.size());

  // Priorities appear next to the frontier, but the drone is far: D is kept, gains unchanged.
  s.addObject(2.0, 5.0f);
  gain.update(s.priorities, s.grid, s.frontiers, far_W);
  for (std::size_t k = 0; k < before.size(); ++k) EXPECT_EQ(gain.nodes()[k].gain, before[k].gain);

  // The drone comes close: D changes, the affected clusters are re-evaluated, their gain rises.
  gain.update(s.priorities, s.grid, s.frontiers, near_W);
  EXPECT_GT(gain.lastStats().voxels_changed, 0);
  EXPECT_GE(gain.lastStats().clusters_reevaluated, 1);
  EXPECT_LT(gain.lastStats().clusters_reevaluated, static_cast<int>(s.frontiers.clusters().size()));
  std::vector<PlannerNode> after = gain.nodes();
  ASSERT_EQ(after.size(), before.size());
  bool rose = false;
  for (std::size_t k = 0; k < before.size(); ++k) {
    EXPECT_EQ(after[k].cluster, before[k].cluster);
    EXPECT_GE(after[k].gain, before[k].gain);
    rose = rose || after[k].gain > before[k].gain;
  }
  EXPECT_TRUE(rose);

  // The priority drops again (re-observed as unrelated): the gains fall back to coverage.
  s.addObject(2.0, 1.0f);
  gain.update(s.priorities, s.grid, s.frontiers, near_W);
  for (std::size_t k = 0; k < before.size(); ++k) EXPECT_EQ(gain.nodes()[k].gain, before[k].gain);
}

TEST(SemanticGain, NewClustersAreScoredAndRemovedOnesDropped) {
  Scene s;
  s.addObject(2.0, 8.0f);
  SemanticGain gain({}, s.g);
  gain.update(s.priorities, s.grid, s.frontiers, Vec3(1.0, 3.0, 0.6));
  const std::size_t n_before = s.frontiers.clusters().size();
  // Explore part of the unknown: the frontier near y < 3 m moves to x = 3 m.
  fillBox(s.grid, Index3(20, 0, 0), Index3(30, 30, s.g.dims().z()), map::VoxelState::kFree);
  s.frontiers.update(s.grid, IndexBox{Index3(19, 0, 0), Index3(31, 31, s.g.dims().z())});
  ASSERT_FALSE(s.frontiers.addedClusters().empty());
  EXPECT_GE(n_before, 2u);
  ASSERT_FALSE(s.frontiers.removedClusters().empty());
  gain.update(s.priorities, s.grid, s.frontiers, Vec3(25, 1.5, 0.6) * 0.1);
  EXPECT_GT(gain.lastStats().clusters_new, 0);
  EXPECT_GT(gain.lastStats().clusters_dropped, 0);
  for (frontier::ClusterId id : s.frontiers.removedClusters())
    EXPECT_EQ(gain.clusterGains(id), nullptr);
  for (const FrontierCluster& cluster : s.frontiers.clusters()) {
    EXPECT_NE(gain.clusterGains(cluster.id), nullptr);
  }
}

TEST(SemanticGain, RecastVisibilityFollowsTheCurrentMap) {
  Scene s;
  s.addObject(2.0, 8.0f);
  GainConfig c;
  c.recast_visibility = true;
  c.evaluator.min_gain = 0.0;
  SemanticGain gain(c, s.g);
  const Vec3 robot(1.0, 3.0, 0.6);
  gain.update(s.priorities, s.grid, s.frontiers, robot);
  // Same as the frontier map's covered sets while the map is unchanged.
  for (const PlannerNode& n : gain.nodes()) {
    const FrontierCluster* cluster = s.frontiers.find(n.cluster);
    const ClusterGains* g = gain.clusterGains(n.cluster);
    for (std::size_t k = 0; k < cluster->viewpoints.size(); ++k)
      EXPECT_EQ(g->visible[k], cluster->viewpoints[k].coverage());
  }
  // Fill the free space between every viewpoint and the frontier with an obstacle slab at x = 1.8
  // m (without updating the frontier map): nothing is visible any more.
  fillBox(s.grid, Index3(18, 0, 0), Index3(19, s.g.dims().y(), s.g.dims().z()),
          map::VoxelState::kOccupied);
  gain.update(s.priorities, s.grid, s.frontiers, robot);
  int checked = 0;
  for (const FrontierCluster& cluster : s.frontiers.clusters()) {
    if (!(cluster.index_box.intersected(gain.diffusion().localBox(robot)).empty())) {
      for (double v : gain.clusterGains(cluster.id)->gains) EXPECT_EQ(v, 0.0);
      checked += static_cast<int>(cluster.viewpoints.size());
    }
  }
  EXPECT_GT(checked, 5);
}

TEST(SemanticGain, StemOriginalDiffusionForgetsVoxelsThatStoppedBeingFrontiers) {
  Scene s;
  s.addObject(2.0, 8.0f);
  GainConfig c;
  c.diffusion.mode = DiffusionMode::kStemOriginal;
  SemanticGain gain(c, s.g);
  gain.update(s.priorities, s.grid, s.frontiers, Vec3(1.0, 3.0, 0.6));
  const VoxelAddress hot = s.g.indexToAddress(Index3(19, 21, 5));  // frontier next to the object
  ASSERT_TRUE(s.frontiers.isFrontier(hot));
  EXPECT_GT(gain.diffusion().value(hot), 4.0);
  ASSERT_FALSE(gain.nodes().empty());
  // Explore behind the old frontier: `hot` stops being a frontier and must not keep its D.
  fillBox(s.grid, Index3(20, 0, 0), Index3(30, 30, s.g.dims().z()), map::VoxelState::kFree);
  s.frontiers.update(s.grid, IndexBox{Index3(19, 0, 0), Index3(31, 31, s.g.dims().z())});
  ASSERT_FALSE(s.frontiers.isFrontier(hot));
  gain.update(s.priorities, s.grid, s.frontiers, Vec3(2.5, 1.5, 0.6));
  EXPECT_GT(gain.lastStats().clusters_dropped, 0);
  EXPECT_EQ(gain.diffusion().value(hot), 1.0);
  for (const PlannerNode& n : gain.nodes()) EXPECT_GE(n.gain, 10.0);
}

TEST(SemanticGain, Deterministic) {
  auto run = [] {
    Scene s;
    s.addObject(1.0, 7.0f);
    s.addObject(4.0, 3.0f);
    SemanticGain gain({}, s.g);
    return gain.update(s.priorities, s.grid, s.frontiers, Vec3(1.0, 3.0, 0.6));
  };
  const std::vector<PlannerNode> a = run();
  const std::vector<PlannerNode> b = run();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].cluster, b[k].cluster);
    EXPECT_EQ(a[k].viewpoint, b[k].viewpoint);
    EXPECT_EQ(a[k].gain, b[k].gain);
  }
}

}  // namespace
}  // namespace stem::gain
