#pragma once
// ClueField: the semantic evidence of a target belief built from the clues of the priority map
// (issue 13, candidate 6, "expected-time objective"). The paper weights a frontier voxel by
// Phi = exp(gamma (D - 1)), so one voxel next to a priority-5 clue outweighs e^16 ~ 9e6 coverage
// voxels and the route chases any mid-priority clue. Here a clue c of priority p_c gives evidence
//
//   s(f) = max_c rel(p_c) exp(-|f - c|^2 / (2 sigma^2)),  |f - c| <= R,   rel(p) = (p - 1) / (p_max
//   - 1),
//
// spread over a few metres (sigma: the distance at which clues co-occur with the target), in
// [0, 1]. The relatedness is measured against the scene's background: p_ref is the most frequent
// priority of the observed surface, and rel(p) = max(0, (p - p_ref) / (p_max - p_ref)), since a
// label that covers most of what is seen (the labelled walls of a building) cannot tell where the
// target is. The surface is counted in clue cells: a cell with a labelled voxel counts at its
// priority, a cell with an occupied voxel of the occupancy map but no label at 1 (unlabelled
// surface, e.g. the rock of a cave whose only labels are markers). So where labels are sparse the
// background is 1 and every clue counts; p_ref is never taken from the clues alone, which made the
// strongest clue its own background once it covered more cells than the others. The max over clues
// (not a sum) keeps a large clue (a rubble pile of many voxels) from counting more than a small
// one. SemanticGain turns s into a normalised belief over the frontier cells: a uniform part of
// mass 1 - M plus a clue part of mass M = clue_mass * max_c rel(p_c) distributed in proportion to s
// (semantic_gain.h), so the clues can move at most M of the probability, whatever the number of
// cells near them.
//
// Clues live on a coarse grid (cell_m): a cell's priority is the largest priority of the observed
// voxels inside it; only cells with a priority above 1 are clues. update() re-reads the cells
// meeting a changed box (of the priority grid and of the occupancy map), so the work per frame is
// bounded by that box.
//
// Thread-safety: none; owned by SemanticGain.

#include <cstdint>
#include <map>
#include <vector>

#include "stem/core/grid.h"
#include "stem/core/types.h"
#include "stem/map/priority_grid.h"

namespace stem::map {
class OccupancyGrid;
}

namespace stem::gain {

/// Parameters of the belief weighting (GainConfig::belief). Defaults: see the file comment.
struct BeliefConfig {
  double cell_m = 0.5;           ///< edge of a clue cell [m], > 0
  double kernel_sigma_m = 1.5;   ///< spread of a clue's evidence [m], > 0
  double kernel_radius_m = 4.5;  ///< clues farther than this do not contribute [m], > 0
  /// Largest share of the target belief the clues may claim (reached with a p_max clue), in
  /// [0, 1): 0.5 = "the target is as likely near the mapped clues as anywhere else".
  double clue_mass = 0.5;
  /// Throws stem::Error naming BeliefConfig.<field>, its value and the accepted range.
  void validate() const;
};

/// One clue cell.
struct Clue {
  Vec3 center_W = Vec3::Zero();  ///< centre of the clue cell [m, world]
  float priority = 0.0f;         ///< largest observed priority in the cell, in (1, p_max]
};

class ClueField {
 public:
  /// `geometry` is the priority grid's; p_max its largest priority (>= 1). Validates the config.
  ClueField(const BeliefConfig& config, const GridGeometry& geometry, double p_max);

  const BeliefConfig& config() const { return config_; }

  /// Re-reads every clue cell that meets `changed`, an index box of both grids
  /// (the union of the boxes returned by map::PriorityGrid::integrate and
  /// map::OccupancyGrid::integrateDepth). `occupancy` gives the unlabelled surface of the
  /// background. Throws stem::Error when a geometry differs.
  void update(const map::PriorityGrid& priorities, const map::OccupancyGrid& occupancy,
              const IndexBox& changed);

  /// s(p_W) in [0, 1] (see the file comment); 0 without clues within kernel_radius_m.
  double relatedness(const Vec3& p_W) const;
  /// Largest rel(p) of all clues (0 without clues).
  double maxRelatedness() const;
  /// rel(p) against the current background priority, in [0, 1].
  double relatednessOf(double priority) const;
  /// The background priority p_ref: the most frequent rounded priority of the surface cells
  /// (unlabelled surface counts as 1; ties go to the lower priority; 1 if nothing was seen).
  int backgroundPriority() const;

  /// Index of the clue cell containing a voxel address of the grid (for memoisation).
  std::int64_t cellOf(VoxelAddress a) const;
  std::int64_t numCells() const { return cell_count_; }
  /// Centre of a clue cell [m, world].
  Vec3 cellCenter(std::int64_t cell) const;
  /// Clue cells by cell index (deterministic order).
  const std::map<std::int64_t, Clue>& clues() const { return clues_; }
  /// Incremented whenever a clue appears, disappears or changes its priority, or the background
  /// priority changes (the evidence depends on both).
  std::uint64_t version() const { return version_; }

 private:
  Index3 cellIndex(const Index3& voxel) const;

  BeliefConfig config_;
  GridGeometry geometry_;
  double p_max_;
  int voxels_per_cell_;  ///< cell edge in voxels (>= 1)
  Index3 cell_dims_;     ///< clue cells per axis
  std::int64_t cell_count_ = 0;
  std::map<std::int64_t, Clue> clues_;
  /// Rounded priority each cell counts at in histogram_: 0 for no surface (never observed, or
  /// free space only), 1 for unlabelled surface or priority-1 labels, else the clue's.
  std::vector<std::uint8_t> surface_class_;
  std::map<int, int> histogram_;  ///< surface cells per rounded priority (no entry for 0)
  std::uint64_t version_ = 0;
};

}  // namespace stem::gain
