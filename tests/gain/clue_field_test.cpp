#include "stem/gain/clue_field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "gain_test_util.h"
#include "stem/core/error.h"
#include "stem/frontier/frontier_map.h"
#include "stem/gain/semantic_gain.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/priority_grid.h"

namespace stem::gain {
namespace {

using test::expectErrorNaming;

const GridGeometry kGeometry(AlignedBox{Vec3(0, 0, 0), Vec3(10, 10, 2)}, 0.1);

TEST(BeliefConfig, BadValuesNameTheField) {
  EXPECT_NO_THROW(BeliefConfig{}.validate());
  BeliefConfig c;
  c.kernel_sigma_m = 0.0;
  expectErrorNaming([&] { c.validate(); }, "BeliefConfig.kernel_sigma_m");
  c = {};
  c.clue_mass = 1.0;  // the clues may never claim the whole belief
  expectErrorNaming([&] { c.validate(); }, "BeliefConfig.clue_mass");
  c.clue_mass = -0.1;
  expectErrorNaming([&] { c.validate(); }, "BeliefConfig.clue_mass");
  c = {};
  c.cell_m = std::numeric_limits<double>::quiet_NaN();
  expectErrorNaming([&] { ClueField f(c, kGeometry, 8.0); }, "BeliefConfig.cell_m");
  expectErrorNaming([&] { ClueField f({}, kGeometry, 0.5); }, "ClueField.p_max");
}

/// An occupancy grid over kGeometry with nothing observed.
map::OccupancyGrid emptyMap() {
  return map::OccupancyGrid(map::OccupancyConfig{}, kGeometry.bounds(), kGeometry.bounds());
}

TEST(ClueField, EvidenceIsZeroWithoutCluesAndAGaussianOfTheRelatedness) {
  map::PriorityGrid priorities({}, kGeometry);
  map::OccupancyGrid occupancy = emptyMap();
  ClueField field({}, kGeometry, 8.0);
  field.update(priorities, occupancy, kGeometry.indexBounds());
  EXPECT_TRUE(field.clues().empty());
  EXPECT_EQ(field.backgroundPriority(), 1);
  EXPECT_DOUBLE_EQ(field.relatedness(Vec3(5, 5, 1)), 0.0);
  EXPECT_DOUBLE_EQ(field.maxRelatedness(), 0.0);

  // One priority-8 voxel on a surface of unlabelled rock (more cells): the rock is the
  // background (1), so the clue has the full relatedness at its cell centre, decaying with
  // distance, 0 beyond R.
  for (int x = 0; x < 20; ++x) occupancy.setState(Index3(x, 10, 3), map::VoxelState::kOccupied);
  const Index3 hot = kGeometry.positionToIndex(Vec3(5.05, 5.05, 0.55));
  priorities.setPriority(hot, 8.0f);
  field.update(priorities, occupancy, IndexBox{Index3(0, 0, 0), Index3(100, 100, 20)});
  ASSERT_EQ(field.clues().size(), 1u);
  const Clue& clue = field.clues().begin()->second;
  EXPECT_EQ(field.backgroundPriority(), 1);
  EXPECT_DOUBLE_EQ(field.maxRelatedness(), 1.0);
  EXPECT_NEAR(field.relatedness(clue.center_W), 1.0, 1e-12);
  const double sigma = field.config().kernel_sigma_m;
  EXPECT_NEAR(field.relatedness(clue.center_W + Vec3(sigma, 0, 0)), std::exp(-0.5), 1e-12);
  EXPECT_DOUBLE_EQ(
      field.relatedness(clue.center_W + Vec3(field.config().kernel_radius_m + 0.1, 0, 0)), 0.0);
  double previous = field.relatedness(clue.center_W);
  for (double d = 0.2; d < 4.0; d += 0.2) {
    const double s = field.relatedness(clue.center_W + Vec3(0, d, 0));
    EXPECT_LT(s, previous);
    EXPECT_GE(s, 0.0);
    previous = s;
  }

  // The walls are labelled priority 3 (a building segmented everywhere) and cover more cells than
  // anything else: they are the background and carry no evidence; the hot clue still stands out.
  const auto version = field.version();
  for (int x = 20; x < 100; ++x) priorities.setPriority(Index3(x, 10, 3), 3.0f);
  field.update(priorities, occupancy, IndexBox{Index3(20, 10, 3), Index3(100, 11, 4)});
  EXPECT_EQ(field.backgroundPriority(), 3);
  EXPECT_GT(field.version(), version);
  EXPECT_DOUBLE_EQ(field.relatednessOf(8.0), 1.0);
  EXPECT_DOUBLE_EQ(field.relatednessOf(3.0), 0.0);
  EXPECT_NEAR(field.relatednessOf(5.5), 0.5, 1e-12);
  EXPECT_NEAR(field.relatedness(clue.center_W), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(field.relatedness(Vec3(9.0, 1.05, 0.35)), 0.0);  // next to the walls only
}

// The cave of the paper: only marker cubes carry labels. Several cells of the strongest clue
// (blood, the target's own markers) outnumber the other clues, but not the unlabelled rock around
// them, so the strongest clue is never its own background (it was, when p_ref came from the clue
// cells alone: the evidence vanished exactly when the drone saw the strongest clue up close).
TEST(ClueField, UnlabelledSurfaceIsTheBackgroundOfSparseMarkers) {
  map::PriorityGrid priorities({}, kGeometry);
  map::OccupancyGrid occupancy = emptyMap();
  ClueField field({}, kGeometry, 8.0);
  for (int x = 0; x < 100; ++x)
    for (int z = 0; z < 20; ++z) occupancy.setState(Index3(x, 50, z), map::VoxelState::kOccupied);
  for (int k = 0; k < 8; ++k) priorities.setPriority(Index3(10 + 5 * k, 45, 5), 8.0f);  // 8 cells
  priorities.setPriority(Index3(80, 45, 5), 6.0f);
  field.update(priorities, occupancy, kGeometry.indexBounds());
  EXPECT_EQ(field.clues().size(), 9u);
  EXPECT_EQ(field.backgroundPriority(), 1);
  EXPECT_DOUBLE_EQ(field.maxRelatedness(), 1.0);
  EXPECT_NEAR(field.relatednessOf(6.0), 5.0 / 7.0, 1e-12);

  // Without the rock surface the clue cells are all that is seen and the mode is the clue.
  ClueField markers_only({}, kGeometry, 8.0);
  markers_only.update(priorities, emptyMap(), kGeometry.indexBounds());
  EXPECT_EQ(markers_only.backgroundPriority(), 8);

  // Rock seen later (an occupancy change only) changes the background: the version moves on.
  const auto version = markers_only.version();
  markers_only.update(priorities, occupancy, kGeometry.indexBounds());
  EXPECT_EQ(markers_only.backgroundPriority(), 1);
  EXPECT_GT(markers_only.version(), version);
}

TEST(ClueField, MaxNotSumAndUnrelatedLabelsAreNoClues) {
  map::PriorityGrid priorities({}, kGeometry);
  ClueField field({}, kGeometry, 8.0);
  // A large clue of priority 5 (many voxels), a background of priority 2 (more cells) and an
  // unrelated label of priority 1.
  for (int x = 20; x < 40; ++x)
    for (int y = 20; y < 40; ++y) priorities.setPriority(Index3(x, y, 3), 5.0f);
  for (int x = 0; x < 100; ++x)
    for (int y = 90; y < 100; ++y) priorities.setPriority(Index3(x, y, 3), 2.0f);
  priorities.setPriority(Index3(80, 80, 3), 1.0f);
  field.update(priorities, emptyMap(), kGeometry.indexBounds());
  EXPECT_EQ(field.backgroundPriority(), 2);
  for (const auto& [id, clue] : field.clues()) EXPECT_GT(clue.priority, 1.0f);
  const double rel5 = 3.0 / 6.0;
  // Inside the pile the evidence never exceeds that of one priority-5 clue.
  EXPECT_LE(field.relatedness(Vec3(3.0, 3.0, 0.35)), rel5 + 1e-12);
  EXPECT_GT(field.relatedness(Vec3(3.0, 3.0, 0.35)), 0.9 * rel5);
  EXPECT_DOUBLE_EQ(field.relatedness(Vec3(8.05, 8.05, 0.35)), 0.0);

  // The pile is re-observed as unrelated: its clues disappear, the version moves on.
  const auto version = field.version();
  for (int x = 20; x < 40; ++x)
    for (int y = 20; y < 40; ++y) priorities.setPriority(Index3(x, y, 3), 1.0f);
  field.update(priorities, emptyMap(), IndexBox{Index3(20, 20, 3), Index3(40, 40, 4)});
  EXPECT_DOUBLE_EQ(field.relatedness(Vec3(3.0, 3.0, 0.35)), 0.0);
  EXPECT_GT(field.version(), version);
}

TEST(ClueField, IncrementalUpdateEqualsAFullRebuild) {
  map::PriorityGrid priorities({}, kGeometry);
  map::OccupancyGrid occupancy = emptyMap();
  ClueField incremental({}, kGeometry, 8.0);
  const Index3 cells[] = {{3, 4, 5}, {50, 51, 6}, {51, 51, 6}, {90, 10, 12}, {7, 77, 1}};
  const float values[] = {8.0f, 3.0f, 6.0f, 2.5f, 1.0f};
  for (int k = 0; k < 5; ++k) {
    priorities.setPriority(cells[k], values[k]);
    incremental.update(priorities, occupancy, IndexBox{cells[k], cells[k] + Index3::Ones()});
  }
  // Unlabelled surface appears, then part of it turns free again.
  for (int x = 0; x < 30; ++x) occupancy.setState(Index3(x, 20, 4), map::VoxelState::kOccupied);
  incremental.update(priorities, occupancy, IndexBox{Index3(0, 20, 4), Index3(30, 21, 5)});
  for (int x = 0; x < 12; ++x) occupancy.setState(Index3(x, 20, 4), map::VoxelState::kFree);
  incremental.update(priorities, occupancy, IndexBox{Index3(0, 20, 4), Index3(12, 21, 5)});
  ClueField full({}, kGeometry, 8.0);
  full.update(priorities, occupancy, kGeometry.indexBounds());
  ASSERT_EQ(incremental.clues().size(), full.clues().size());
  for (const auto& [id, clue] : full.clues()) {
    ASSERT_TRUE(incremental.clues().count(id));
    EXPECT_EQ(incremental.clues().at(id).priority, clue.priority);
  }
  EXPECT_EQ(incremental.backgroundPriority(), full.backgroundPriority());
  EXPECT_EQ(full.backgroundPriority(),
            1);  // 18 unlabelled surface voxels = 4 cells (5 voxels each)
  const GridGeometry other(AlignedBox{Vec3(0, 0, 0), Vec3(5, 5, 2)}, 0.1);
  map::PriorityGrid wrong({}, other);
  expectErrorNaming([&] { full.update(wrong, occupancy, other.indexBounds()); },
                    "ClueField::update: the priority grid");
  map::OccupancyGrid wrong_map(map::OccupancyConfig{}, other.bounds(), other.bounds());
  expectErrorNaming([&] { full.update(priorities, wrong_map, other.indexBounds()); },
                    "ClueField::update: the occupancy grid");
}

// ---------------------------------------------------------------------------------------------
// SemanticGain with belief weighting: a known free slab x < 2 m, unknown beyond (frontier plane at
// x = 2 m split into clusters along y), one clue in front of the frontier at y = 1 m.

void fillFree(map::OccupancyGrid& grid, int x_end) {
  const Index3& d = grid.geometry().dims();
  for (int x = 0; x < x_end; ++x)
    for (int y = 0; y < d.y(); ++y)
      for (int z = 0; z < d.z(); ++z) grid.setState(Index3(x, y, z), map::VoxelState::kFree);
}

struct Slab {
  AlignedBox map{Vec3(0, 0, 0), Vec3(4, 8, 1.2)};
  map::OccupancyGrid grid{map::OccupancyConfig{}, map, map};
  const GridGeometry& g = grid.geometry();
  map::PriorityGrid priorities{map::PriorityConfig{}, g};
  frontier::FrontierConfig fc = [] {
    frontier::FrontierConfig c;
    c.min_coverage = 1;
    c.min_height_m = 0.0;
    return c;
  }();
  frontier::FrontierMap frontiers{fc, grid};
  Slab() {
    fillFree(grid, 20);
    frontiers.updateAll(grid);
  }
};

const PlannerNode* nodeNear(const std::vector<PlannerNode>& nodes, double y) {
  const PlannerNode* best = nullptr;
  for (const auto& n : nodes)
    if (best == nullptr || std::abs(n.position_W.y() - y) < std::abs(best->position_W.y() - y))
      best = &n;
  return best;
}

/// Sets one voxel to priority p and tells the gain.
void setClue(Slab& s, SemanticGain& gain, const Vec3& p_W, float p) {
  const Index3 i = s.g.positionToIndex(p_W);
  s.priorities.setPriority(i, p);
  gain.updateClues(s.priorities, s.grid, IndexBox{i, i + Index3::Ones()});
}

TEST(SemanticGain, BeliefGainsAreNormalisedAndBoundedByTheClueMass) {
  Slab s;
  GainConfig c;
  c.weighting = GainWeighting::kBelief;
  c.evaluator.min_gain = 0.0;
  SemanticGain gain(c, s.g);
  const Vec3 robot(1.0, 4.0, 0.6);
  const std::vector<PlannerNode> before = gain.update(s.priorities, s.grid, s.frontiers, robot);
  ASSERT_GE(before.size(), 3u);
  for (const auto& n : before) EXPECT_DOUBLE_EQ(n.gain, n.visible);  // no clue: coverage counts

  // A background of priority 2 far from the frontier, and blood (8) next to it at y = 1 m.
  for (double x = 0.05; x < 1.0; x += 0.1) setClue(s, gain, Vec3(x, 7.95, 0.05), 2.0f);
  setClue(s, gain, Vec3(1.75, 1.0, 0.55), 8.0f);
  const std::vector<PlannerNode> after = gain.update(s.priorities, s.grid, s.frontiers, robot);
  ASSERT_EQ(after.size(), before.size());
  const double m = c.belief.clue_mass;  // max rel = 1 (blood against the background 2)
  double n_cells = 0.0;
  for (const auto& cluster : s.frontiers.clusters()) n_cells += cluster.coverage_cells.size();
  for (std::size_t k = 0; k < after.size(); ++k) {
    // Never below the uniform share, never above it plus the whole clue mass.
    EXPECT_GE(after[k].gain, (1.0 - m) * after[k].visible - 1e-9);
    EXPECT_LE(after[k].gain, (1.0 - m) * after[k].visible + m * n_cells + 1e-9);
  }
  const PlannerNode* near = nodeNear(after, 1.0);
  const PlannerNode* far = nodeNear(after, 7.0);
  EXPECT_GT(near->gain, near->visible);  // the clue moves belief towards its frontier ...
  EXPECT_LT(far->gain, far->visible);    // ... away from the others
  EXPECT_GT(near->gain / near->visible, 2.0 * far->gain / far->visible);

  // The target is found: no belief is left for the clues, every gain is its coverage count again.
  EXPECT_GT(gain.clueMass(), 0.0);
  gain.resolveTarget();
  const std::vector<PlannerNode> resolved = gain.update(s.priorities, s.grid, s.frontiers, robot);
  ASSERT_EQ(resolved.size(), before.size());
  for (const auto& n : resolved) {
    EXPECT_DOUBLE_EQ(n.gain, n.visible);
    EXPECT_EQ(n.clue_share, 0.0);
  }
  EXPECT_EQ(gain.clueMass(), 0.0);
}

TEST(SemanticGain, WithoutRescoreClustersKeepTheirBirthGains) {
  for (const bool rescore : {true, false}) {
    Slab s;
    GainConfig c;  // the paper's diffusion weighting, as stem-original uses it
    c.evaluator.min_gain = 0.0;
    c.rescore = rescore;
    SemanticGain gain(c, s.g);
    const Vec3 robot(1.0, 1.0, 0.6);
    const std::vector<PlannerNode> before = gain.update(s.priorities, s.grid, s.frontiers, robot);
    // A hot object right in front of the frontier near the robot: D of its frontier changes.
    for (int y = 8; y < 12; ++y)
      for (int z = 4; z < 7; ++z) s.priorities.setPriority(Index3(19, y, z), 8.0f);
    const std::vector<PlannerNode> after = gain.update(s.priorities, s.grid, s.frontiers, robot);
    EXPECT_GT(gain.lastStats().voxels_changed, 0);
    bool changed = false;
    for (std::size_t k = 0; k < after.size(); ++k) changed |= after[k].gain != before[k].gain;
    EXPECT_EQ(changed, rescore) << "rescore = " << rescore;
  }
}

TEST(SemanticGain, NodesWithoutMinGainKeepClustersBelowIMin) {
  Slab s;
  GainConfig c;
  c.evaluator.min_gain = 1e9;  // nothing passes I_min
  SemanticGain gain(c, s.g);
  EXPECT_TRUE(gain.update(s.priorities, s.grid, s.frontiers, Vec3(1, 4, 0.6)).empty());
  const std::vector<PlannerNode> fallback = gain.nodesWithoutMinGain(s.frontiers);
  ASSERT_FALSE(fallback.empty());
  for (const auto& n : fallback) {
    EXPECT_GT(n.gain, 0.0);
    EXPECT_LT(n.gain, 1e9);
    const ClusterGains* g = gain.clusterGains(n.cluster);
    ASSERT_NE(g, nullptr);
    for (const double other : g->gains) EXPECT_LE(other, n.gain);
  }
}

}  // namespace
}  // namespace stem::gain
