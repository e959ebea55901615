#pragma once
// Object finder of the original STEM implementation (stem_original.md 3.4), re-implemented in
// double precision: semantic objects are clusters of occupied voxels that carry a priority, kept
// as padded axis-aligned boxes in a persistent global list.
//
// One update() over a local index box:
//  1. Points: centres of the voxels in the box that are OCCUPIED and have priority >= min_priority
//     (ascending voxel address).
//  2. Conditional Euclidean clustering: two points are linked when their centres are within
//     cluster_tolerance_m and their priorities differ by at most max_priority_difference; clusters
//     are the connected components, kept when their size is in [min_cluster_size,
//     max_cluster_size] (larger ones are discarded, as the original's library does).
//  3. Object of a cluster: the bounding box of its voxel centres padded by box_padding_m per side,
//     priority = mean priority of its points.
//  4. Each new object is merged into the FIRST global object it is similar to (else appended).
//     Similar: |priority difference| <= max_merge_priority_difference and the intersection volume
//     exceeds local_overlap_threshold of either box's own volume. Merge = union box, priority =
//     mean of the two.
//  5. One pass of pairwise merging of the global list (i < j, the same test with
//     global_overlap_threshold): j is absorbed into i and deleted.
// Objects are never deleted otherwise (also when their voxels become free), as in the original.
//
// Deterministic: the points, clusters and objects are processed in ascending voxel address / list
// order; no hash containers. Frames: world W, metres.
//
// Thread-safety: none; owned and driven by the planning loop.

#include <array>
#include <cstdint>
#include <vector>

#include "stem/core/grid.h"
#include "stem/core/types.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/priority_grid.h"

namespace stem::gain {

/// Parameters. Defaults: the original STEM values (stem_original.md 3.4).
struct ObjectFinderConfig {
  double min_priority = 1.0;  ///< p_min: voxels with priority >= this are points, in [1, 1e6]
  double cluster_tolerance_m = 0.15;           ///< link distance of voxel centres [m], > 0
  double max_priority_difference = 0.1;        ///< link condition |dp|, >= 0
  int min_cluster_size = 5;                    ///< clusters need >= this many voxels, >= 1
  int max_cluster_size = 100;                  ///< ... and <= this many, >= min_cluster_size
  double box_padding_m = 0.02;                 ///< per side [m], > 0 (boxes need a volume)
  double local_overlap_threshold = 0.5;        ///< new -> global merge, in [0, 1)
  double global_overlap_threshold = 0.5;       ///< global pairwise merge, in [0, 1)
  double max_merge_priority_difference = 0.8;  ///< merge condition |dp|, >= 0

  /// Throws stem::Error naming ObjectFinderConfig.<field>, its value and the accepted range.
  void validate() const;
};

/// One semantic object: a padded box in the world frame with a mean priority.
struct SemanticObject {
  std::int64_t id = -1;   ///< unique over the finder's lifetime, increasing in creation order
  AlignedBox box_W;       ///< padded axis-aligned box [m, world]
  double priority = 0.0;  ///< mean priority, in [1, p_max]
  int voxels = 0;         ///< points of the cluster that created it (sum over merges)

  /// Box centre (the original's centroid) [m, world].
  Vec3 centroid_W() const { return box_W.center(); }
  /// The 8 box corners, index bit 0 -> x max, bit 1 -> y max, bit 2 -> z max.
  std::array<Vec3, 8> corners_W() const;
};

/// Fractions of a's and b's own volumes covered by their intersection (0 when disjoint or when a
/// box has no volume).
struct OverlapRatios {
  double of_a = 0.0;
  double of_b = 0.0;
};
OverlapRatios overlapRatios(const AlignedBox& a, const AlignedBox& b);

/// The merge test of steps 4 and 5: |dp| <= max_priority_difference and an overlap ratio (of either
/// box) > overlap_threshold.
bool objectsSimilar(const SemanticObject& a, const SemanticObject& b, double overlap_threshold,
                    double max_priority_difference);

/// Counters of the last ObjectFinder::update.
struct ObjectFinderStats {
  std::int64_t points = 0;       ///< occupied voxels with priority >= min_priority
  int clusters = 0;              ///< connected components
  int clusters_too_small = 0;    ///< discarded (< min_cluster_size)
  int clusters_too_large = 0;    ///< discarded (> max_cluster_size)
  int objects_detected = 0;      ///< objects of this pass
  int merged_into_existing = 0;  ///< ... merged into a global object
  int appended = 0;              ///< ... appended as new global objects
  int merged_globally = 0;       ///< global objects absorbed in step 5
};

class ObjectFinder {
 public:
  /// Validates the config (throws stem::Error).
  explicit ObjectFinder(const ObjectFinderConfig& config = {});

  const ObjectFinderConfig& config() const { return config_; }

  /// One detection and fusion pass over `local_box` (any index box; clipped to the map). The two
  /// grids must share their geometry (throws stem::Error otherwise). Returns the global object
  /// list (list order = creation order of the survivors); the reference is valid until the next
  /// update() or clear(). Work: the box volume plus the objects squared.
  const std::vector<SemanticObject>& update(const map::PriorityGrid& priorities,
                                            const map::OccupancyGrid& occupancy,
                                            const IndexBox& local_box);
  /// Steps 1-3 only (no fusion, no state change): the objects found in `local_box`, in order of
  /// their lowest voxel address, with id -1.
  std::vector<SemanticObject> detect(const map::PriorityGrid& priorities,
                                     const map::OccupancyGrid& occupancy, const IndexBox& local_box,
                                     ObjectFinderStats* stats = nullptr) const;

  /// The global object list of the last update().
  const std::vector<SemanticObject>& objects() const { return objects_; }
  const ObjectFinderStats& lastStats() const { return stats_; }
  /// Forgets every object (ids keep increasing).
  void clear() { objects_.clear(); }

 private:
  ObjectFinderConfig config_;
  std::vector<SemanticObject> objects_;
  std::int64_t next_id_ = 0;
  ObjectFinderStats stats_;
};

}  // namespace stem::gain
