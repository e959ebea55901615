#pragma once
// Priority map of the STEM paper ("Priority Map"): one scalar semantic priority per voxel of the
// occupancy grid's geometry, updated from a 4D point cloud (x, y, z, priority) by
// p <- (1 - alpha) p + alpha p_w. A voxel that was never observed holds kNoPriority (0), which is
// distinct from every valid priority (>= 1), so consumers (frontier diffusion) can ignore it.
//
// Thread-safety: none; owned and driven by the planning loop.

#include <cstdint>
#include <utility>
#include <vector>

#include "stem/core/grid.h"
#include "stem/core/paged_array.h"
#include "stem/core/types.h"

namespace stem::map {

class OccupancyGrid;

/// One point of the 4D priority cloud: world position [m] and priority in [1, p_max].
struct PriorityPoint {
  Vec3 p_W = Vec3::Zero();
  float priority = 0.0f;
};
using PriorityCloud = std::vector<PriorityPoint>;

/// Parameters of the priority update. Defaults: the paper's table (alpha 0.9, p_max 8).
struct PriorityConfig {
  double alpha = 0.9;  ///< learning rate of p <- (1 - alpha) p + alpha p_w, in (0, 1]
  double p_max = 8.0;  ///< largest priority; larger point priorities are clamped, >= 1
  /// Only voxels that are occupied in the occupancy grid are updated (the original STEM rule: the
  /// points lie on surfaces). False updates any voxel in the map.
  bool only_occupied = true;
  /// True: the points of one cloud falling into the same voxel are averaged and the voxel receives
  /// one update per cloud. False: one update per point in cloud order (original STEM behaviour).
  bool one_update_per_voxel = true;
  /// True: the first observation of a voxel starts from 0, giving alpha * p_w (original STEM).
  /// False: the first observation sets p = p_w (there is no prior to blend with).
  bool first_observation_from_zero = false;

  /// Throws stem::Error naming PriorityConfig.<field>.
  void validate() const;
  /// The original STEM implementation's behaviour (stem_original.md 1.4): alpha 0.9, one update per
  /// point, first observation 0.9 * p_w.
  static PriorityConfig stemOriginal();
};

/// Whether PriorityGrid::integrate applies PriorityConfig::only_occupied to a cloud.
enum class OccupancyRule : std::uint8_t {
  kFromConfig,  ///< as PriorityConfig::only_occupied says
  /// Every voxel is updated: for points beyond the occupancy map's range (a semantic range longer
  /// than max_ray_length_m), whose surfaces the occupancy grid has not integrated.
  kIgnore,
};

/// Counters of the last PriorityGrid::integrate call.
struct PriorityUpdateStats {
  std::int64_t points = 0;               ///< points in the cloud
  std::int64_t points_invalid = 0;       ///< non-finite position or priority < 1 (ignored)
  std::int64_t points_outside = 0;       ///< outside the map (ignored)
  std::int64_t points_not_occupied = 0;  ///< rejected by only_occupied
  std::int64_t voxels_updated = 0;       ///< distinct voxels updated
};

/// Copy of the priorities in a bounded box: dense values in the grid's address order (x-major, z
/// fastest) restricted to `box`; kNoPriority marks never-observed voxels.
struct PrioritySection {
  IndexBox box;
  std::vector<float> values;

  /// Priority at a grid index inside `box` (asserted).
  float at(const Index3& i) const;
};

class PriorityGrid {
 public:
  /// Marker of a never-observed voxel. Valid priorities are >= 1.
  static constexpr float kNoPriority = 0.0f;

  /// Allocates one float per voxel of `geometry` (all kNoPriority). Validates the config.
  PriorityGrid(const PriorityConfig& config, const GridGeometry& geometry);

  const PriorityConfig& config() const { return config_; }
  const GridGeometry& geometry() const { return geometry_; }

  /// Updates the grid from a cloud. `occupancy` must have the same geometry (throws otherwise); it
  /// is read for the only_occupied rule and should already contain the same frame's depth. Invalid
  /// points (non-finite position, priority NaN or < 1) and points outside the map are ignored;
  /// priorities above p_max are clamped. Returns the index box of the updated voxels. Work is
  /// O(n log n) in the cloud size, independent of the map size.
  IndexBox integrate(const PriorityCloud& cloud, const OccupancyGrid& occupancy,
                     OccupancyRule rule = OccupancyRule::kFromConfig);
  const PriorityUpdateStats& lastUpdateStats() const { return stats_; }

  /// Priority of a voxel, kNoPriority when never observed (or outside the map).
  float priority(const Index3& i) const {
    return geometry_.contains(i) ? priorityAt(geometry_.indexToAddress(i)) : kNoPriority;
  }
  float priority(const Vec3& p_W) const {
    return geometry_.contains(p_W) ? priority(geometry_.positionToIndex(p_W)) : kNoPriority;
  }
  float priorityAt(VoxelAddress a) const { return values_.get(a); }
  bool isObserved(const Index3& i) const { return priority(i) != kNoPriority; }
  bool isObservedAt(VoxelAddress a) const { return priorityAt(a) != kNoPriority; }
  /// Number of voxels ever observed (O(1)).
  std::int64_t numObserved() const { return num_observed_; }
  /// Bytes held by the per-voxel priorities (pages written so far and the page table).
  std::size_t voxelMemoryBytes() const { return values_.memoryBytes(); }

  /// Index box of the voxels within `half_extent_m` (per axis) of `center_W`, clipped to the map.
  /// Throws stem::Error for a non-finite centre or a negative / non-finite half extent.
  IndexBox localBox(const Vec3& center_W, const Vec3& half_extent_m) const;
  /// Copies the local section around `center_W` (see localBox). Work is bounded by the box volume.
  PrioritySection localSection(const Vec3& center_W, const Vec3& half_extent_m) const;
  /// Calls f(const Index3&, float priority) for every observed voxel in `box` (clipped to the map).
  template <typename F>
  void forEachObserved(const IndexBox& box, F&& f) const {
    const IndexBox b = box.intersected(geometry_.indexBounds());
    if (b.empty()) return;
    for (int x = b.min.x(); x < b.max.x(); ++x) {
      for (int y = b.min.y(); y < b.max.y(); ++y) {
        const VoxelAddress base = geometry_.indexToAddress(Index3(x, y, 0));
        for (int z = b.min.z(); z < b.max.z(); ++z) {
          const float p = values_.get(base + z);
          if (p != kNoPriority) f(Index3(x, y, z), p);
        }
      }
    }
  }

  /// Sets a voxel's priority directly (tests, priors); kNoPriority resets it to never observed.
  /// Throws for an index outside the map or a priority that is neither kNoPriority nor in [1,
  /// p_max].
  void setPriority(const Index3& i, float priority);

 private:
  void update(VoxelAddress a, float p_w);

  PriorityConfig config_;
  GridGeometry geometry_;
  PagedArray<float> values_;  ///< per voxel, pages allocated on the first write
  std::int64_t num_observed_ = 0;
  PriorityUpdateStats stats_;
  std::vector<std::pair<VoxelAddress, float>> scratch_;  ///< reused per call
};

}  // namespace stem::map
