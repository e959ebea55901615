#pragma once
// SemanticGain: the per-iteration entry point of the semantic active perception (ARCHITECTURE step
// 3). It owns the frontier diffusion D and the gains of every frontier viewpoint, keeps them
// consistent with the priority map and the frontier structure, and hands the planner its nodes.
//
// Call once per planning iteration, after map::PriorityGrid::integrate and FrontierMap::update:
//
//   const std::vector<PlannerNode>& nodes = gain.update(priorities, occupancy, frontiers, p_W);
//
// What update() does (work bounded by the local region and the changed clusters, never the map):
//  1. Reconciles its per-cluster cache with frontiers.clusters(): clusters it has not seen are new,
//     cached clusters that no longer exist are dropped. Cluster ids are never reused and a cluster
//     never changes during its lifetime (frontier_map.h), so this is exact however often
//     FrontierMap::update ran in between.
//  2. Diffusion: every voxel of a new cluster is diffused (so no frontier voxel ever carries a
//  stale
//     D from an earlier life, even when the cluster reaches outside the local region); for existing
//     clusters whose box meets the local region (DiffusionConfig::local_half_extent_m around
//     robot_position_W) the voxels inside the region are re-diffused. D of frontier voxels outside
//     the region is kept. With DiffusionMode::kStemOriginal (frontier values feed each other),
//     voxels of vanished clusters that are no longer frontiers are reset so they stop feeding.
//  3. Gains: I(nu) is (re)computed for every viewpoint of a new cluster and of every cluster with
//  at
//     least one voxel whose D changed (by more than DiffusionConfig::change_tolerance). Unlike
//     FUEL, which scores coverage once at cluster creation, semantic gains follow D.
//  4. Planner nodes: ONE node per cluster = its best viewpoint by I(nu) among those with
//     I(nu) >= I_min (ties: the earlier viewpoint in the cluster's list). Clusters without such a
//     viewpoint give no node (dormant for the planner).
//
// Why one node per cluster (the original implementation's rule, stem_original.md 3.3) rather than
// the paper's "plan over the viewpoint set": the viewpoints of one cluster are alternative poses
// that observe (largely) the same frontier cells, so giving each its own weighted node would count
// those cells' Phi several times in the weighted-latency objective and pull the tour towards
// clusters that merely have many viewpoints. Each viewpoint's F_nu is a subset of its own cluster's
// coverage cells (frontier_map.h) and clusters are disjoint, so with one node per cluster every
// frontier cell contributes its Phi to at most one node. A set-cover assignment (several nodes per
// cluster over disjoint cell subsets) would be the refinement; it is not implemented.
//
// GainWeighting::kBelief (issue 13): a viewpoint's gain is the target belief it would reveal, in
// units of one frontier cell of the uniform prior. With N coverage cells over all clusters, the
// clue evidence s(f) (clue_field.h), S = sum of s over those cells and M = clue_mass * (largest
// clue relatedness), the belief of a cell is ((1 - M) + M N s(f) / S) / N, so
//
//   I(nu) = (1 - M) |F_nu| + M N sum_{f in F_nu} s(f) / S       (= |F_nu| without clues),
//
// the total over all cells is N, and the clues move at most M of it however many cells lie near
// them: a small frontier patch next to the only strong clue can carry half of the belief. I_min
// then keeps the paper's meaning (cells of uniform belief). N and S change every iteration, so
// the gains of every cluster are re-assigned each update() from the stored |F_nu| and sums.
//
// F_nu: the viewpoint's `covered` cells (visible coverage cells of its cluster, computed by the
// frontier map with frontier::isVoxelVisible when the cluster was created), or, with
// GainConfig::recast_visibility, the cluster's coverage cells re-tested on the current occupancy
// grid whenever the gain is recomputed. NOTE for the planner configuration: FrontierMap drops
// viewpoints that cover fewer than FrontierConfig::min_coverage cells before any gain is known;
// since I(nu) >= |F_nu|, STEM's I_min on the semantic gain needs FrontierConfig::min_coverage <=
// I_min (e.g. 1) so that small but semantically hot viewpoints survive to be scored here.
//
// Thread-safety: none; owned and driven by the planning loop.

#include <cstdint>
#include <span>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "stem/core/grid.h"
#include "stem/core/types.h"
#include "stem/frontier/frontier_map.h"
#include "stem/gain/clue_field.h"
#include "stem/gain/frontier_diffusion.h"
#include "stem/gain/viewpoint_evaluator.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/priority_grid.h"

namespace stem::gain {

/// How a frontier voxel is weighted in I(nu).
enum class GainWeighting : std::uint8_t {
  kDiffusion,  ///< the paper: Phi(f) = max(exp(gamma (D(f) - 1)), 1) of the frontier diffusion
  /// Normalised target belief (see below and clue_field.h); D is not computed.
  kBelief,
};
std::string_view toString(GainWeighting weighting);
/// "diffusion" / "belief"; throws stem::Error naming `where` otherwise.
GainWeighting parseGainWeighting(std::string_view name,
                                 std::string_view where = "GainConfig.weighting");

/// All parameters of the semantic gain. Defaults: the paper's table.
struct GainConfig {
  DiffusionConfig diffusion;
  ViewpointEvaluatorConfig evaluator;
  GainWeighting weighting = GainWeighting::kDiffusion;
  BeliefConfig belief;  ///< used with GainWeighting::kBelief
  /// True: gains of existing clusters are recomputed when their weights change (D changed in the
  /// local region, or the clue field changed). False: a cluster keeps the gains of its creation
  /// (FUEL and the original STEM code, stem_original.md 2.3).
  bool rescore = true;
  /// False: F_nu = Viewpoint::covered as computed by the frontier map at cluster creation (FUEL).
  /// True: F_nu = the cluster's coverage cells visible on the current occupancy grid, re-cast with
  /// frontier::visibleVoxels (camera of the FrontierMap's config) whenever a gain is recomputed.
  bool recast_visibility = false;

  /// Throws stem::Error naming GainConfig.<sub-config>.<field>.
  void validate() const;
};

/// One node of the planner: a cluster represented by its best viewpoint.
struct PlannerNode {
  frontier::ClusterId cluster = frontier::kNoCluster;
  frontier::ViewpointId viewpoint = -1;
  Vec3 position_W = Vec3::Zero();  ///< viewpoint position (body/camera) [m, world]
  double yaw_rad = 0.0;            ///< viewpoint yaw in (-pi, pi]
  double gain = 0.0;               ///< I(nu) of this viewpoint, >= I_min (the planner's weight)
  int visible = 0;                 ///< |F_nu|
  /// GainWeighting::kBelief: the clue part of the belief this viewpoint reveals, as a fraction of
  /// all target belief, M sum_{F_nu} s(f) / S (0 without clues or with kDiffusion).
  double clue_share = 0.0;
};

/// Gains of all viewpoints of one cluster (parallel to FrontierCluster::viewpoints).
struct ClusterGains {
  frontier::ClusterId cluster = frontier::kNoCluster;
  std::vector<double> gains;      ///< I(nu) per viewpoint
  std::vector<int> visible;       ///< |F_nu| per viewpoint
  std::vector<double> clue_sums;  ///< sum of the clue evidence s(f) over F_nu (kBelief)
  int best = -1;                  ///< index of the node viewpoint; -1 when none passes I_min
  int best_any = -1;  ///< index of the highest-gain viewpoint with a gain > 0 (no I_min)
  std::int64_t evaluated_iteration = -1;  ///< update() call that last computed the gains
};

/// Counters of the last SemanticGain::update call, for benchmarks and diagnostics.
struct GainUpdateStats {
  int clusters = 0;              ///< clusters of the frontier map
  int clusters_new = 0;          ///< seen for the first time
  int clusters_dropped = 0;      ///< cached clusters that no longer exist
  int clusters_in_region = 0;    ///< existing clusters meeting the local region
  int clusters_reevaluated = 0;  ///< gains recomputed (new + D changed)
  std::int64_t voxels_diffused = 0;
  std::int64_t voxels_changed = 0;
  std::int64_t viewpoints_evaluated = 0;
  int nodes = 0;
};

class SemanticGain {
 public:
  /// Validates the config; `geometry` is the map's grid geometry (occupancy = priority grid).
  SemanticGain(const GainConfig& config, const GridGeometry& geometry);

  const GainConfig& config() const { return config_; }

  /// One planning iteration (see the file comment). The three maps must share `geometry` (throws
  /// stem::Error otherwise), robot_position_W must be finite (throws). Returns the planner nodes in
  /// ascending cluster id; the reference is valid until the next update().
  const std::vector<PlannerNode>& update(const map::PriorityGrid& priorities,
                                         const map::OccupancyGrid& occupancy,
                                         const frontier::FrontierMap& frontiers,
                                         const Vec3& robot_position_W);

  /// Nodes of the last update().
  const std::vector<PlannerNode>& nodes() const { return nodes_; }
  /// Like nodes(), without the I_min filter: per cluster its highest-gain viewpoint with a gain
  /// > 0 (the planner's search-aware termination falls back to these, LoopConfig).
  std::vector<PlannerNode> nodesWithoutMinGain(const frontier::FrontierMap& frontiers) const;

  /// Gives the clue field the voxels that changed: the union of the boxes returned by
  /// map::PriorityGrid::integrate and map::OccupancyGrid::integrateDepth (ClueField::update); call
  /// after every frame. No-op unless weighting is kBelief.
  void updateClues(const map::PriorityGrid& priorities, const map::OccupancyGrid& occupancy,
                   const IndexBox& changed);
  const ClueField& clues() const { return clues_; }
  /// kBelief: the target is found, so there is no belief left for the clues to move: from the next
  /// update() on, M = 0 and every gain is its coverage count |F| (I_min in frontier cells again).
  void resolveTarget() { target_resolved_ = true; }
  /// kBelief: M, the share of the target belief that the clues move, as of the last update() (0
  /// without clues or with kDiffusion).
  double clueMass() const { return clue_mass_; }
  /// Gains of every viewpoint of a cluster as of the last update(); nullptr for unknown clusters.
  const ClusterGains* clusterGains(frontier::ClusterId id) const;
  /// The diffusion D(f) (read access for visualisation, tests and other planners).
  const FrontierDiffusion& diffusion() const { return diffusion_; }
  const ViewpointEvaluator& evaluator() const { return evaluator_; }
  const GainUpdateStats& lastStats() const { return stats_; }

 private:
  struct Entry {
    ClusterGains gains;
    std::int64_t seen = -1;            ///< last update() in which the cluster existed
    std::vector<VoxelAddress> voxels;  ///< copy of the cluster's voxels (kStemOriginal only)
    std::uint64_t clue_version = 0;    ///< ClueField::version() when last evaluated (kBelief)
  };

  /// s(f) of a frontier voxel (kBelief), memoised per clue cell and clue-field version.
  double clueEvidence(VoxelAddress a);
  /// kBelief: gains of every cluster from the normalised belief of this iteration.
  void assignBeliefGains(const frontier::FrontierMap& frontiers);
  /// Planner node of viewpoint k of `cluster`.
  PlannerNode node(const frontier::FrontierCluster& cluster, const ClusterGains& g,
                   std::size_t k) const;
  /// Picks best / best_any of `g` from its gains.
  void chooseBest(ClusterGains& g) const;

  void evaluate(const map::OccupancyGrid& occupancy, const frontier::FrontierMap& frontiers,
                const frontier::FrontierCluster& cluster, ClusterGains& out);

  GainConfig config_;
  GridGeometry geometry_;
  FrontierDiffusion diffusion_;
  ViewpointEvaluator evaluator_;
  ClueField clues_;
  std::vector<float> belief_memo_;                  ///< per clue cell (kBelief)
  std::vector<std::uint64_t> belief_memo_version_;  ///< clue version of belief_memo_ + 1
  std::unordered_map<frontier::ClusterId, Entry> cache_;
  std::vector<PlannerNode> nodes_;
  std::int64_t iteration_ = 0;
  bool target_resolved_ = false;  ///< resolveTarget() was called
  double clue_mass_ = 0.0;        ///< M of the last assignBeliefGains
  double clue_sum_ = 0.0;         ///< S of the last assignBeliefGains
  GainUpdateStats stats_;
  // Scratch buffers reused across calls.
  std::vector<VoxelAddress> region_voxels_;
  std::vector<VoxelAddress> changed_;
  std::vector<VoxelAddress> visible_cells_;
  std::vector<std::uint8_t> visible_flags_;
  std::vector<std::uint8_t> is_new_;
};

}  // namespace stem::gain
