#pragma once
// The 4D priority point cloud of the STEM paper ("Priority Map"): back-projection of a priority
// mask with its depth image into world points (x, y, z, priority), and its post-processing
// (voxel-grid filter, statistical outlier removal; radius outlier removal as the original code).
// The cloud type itself (map::PriorityPoint / map::PriorityCloud) lives in
// stem/map/priority_grid.h, which consumes it.

#include <cstdint>
#include <string_view>

#include "stem/core/camera.h"
#include "stem/core/image.h"
#include "stem/core/types.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/priority_grid.h"

namespace stem::perception {

/// Pixel sampling and range limits of the back-projection; use fromOccupancy() to share the
/// occupancy integration's values (the paper uses the same skip and ranges for both).
struct BackProjectionConfig {
  int pixel_skip = 4;             ///< every n-th row and column, >= 1
  int border_margin_px = 2;       ///< pixels skipped on each border, >= 0
  double min_depth_m = 0.2;       ///< depths below are skipped
  double max_ray_length_m = 3.0;  ///< points farther from the camera than this are skipped

  void validate() const;
  static BackProjectionConfig fromOccupancy(const map::OccupancyConfig& config);
};

/// Back-projects every sampled pixel with a semantic label (mask value > 0) and a valid depth into
/// the world frame: p_W = T_W_C * (pixelRay(u, v) * depth), priority = mask value. Pixels without a
/// label, with an invalid depth (NaN, inf, <= 0, < min_depth_m) or farther than max_ray_length_m
/// contribute no point (there is no surface to attach the priority to). Throws stem::Error for an
/// empty image, depth and mask of different sizes, a size different from the intrinsics, invalid
/// intrinsics or a non-finite pose. The output is cleared first and its capacity reused.
void backProjectPriorityMask(const DepthImage& depth, const PriorityMask& mask,
                             const CameraIntrinsics& intrinsics, const Transform& T_W_C,
                             const BackProjectionConfig& config, map::PriorityCloud& out);
map::PriorityCloud backProjectPriorityMask(const DepthImage& depth, const PriorityMask& mask,
                                           const CameraIntrinsics& intrinsics,
                                           const Transform& T_W_C,
                                           const BackProjectionConfig& config = {});

/// Voxel-grid filter: points in the same cubic leaf (edge leaf_m, leaves aligned at the world
/// origin) are replaced by their centroid with the mean priority. Output order: by leaf key
/// (deterministic). Throws for leaf_m not finite or <= 0.
map::PriorityCloud voxelGridFilter(const map::PriorityCloud& cloud, double leaf_m);

/// Statistical outlier removal (as PCL's StatisticalOutlierRemoval): for each point the mean
/// distance d_i to its k nearest neighbours (itself excluded) is computed; points with
/// d_i > mean(d) + stddev_multiplier * stddev(d) are removed. Neighbour search with nanoflann.
/// Clouds with at most k points are returned unchanged. Throws for k < 1 or a negative multiplier.
map::PriorityCloud removeStatisticalOutliers(const map::PriorityCloud& cloud, int k,
                                             double stddev_multiplier);

/// Radius outlier removal (the original STEM code): keeps points with at least `min_neighbours`
/// other points within `radius_m`. Throws for a radius not finite or <= 0 or min_neighbours < 0.
map::PriorityCloud removeRadiusOutliers(const map::PriorityCloud& cloud, double radius_m,
                                        int min_neighbours);

enum class OutlierFilter : std::uint8_t { kNone, kStatistical, kRadius };
std::string_view toString(OutlierFilter filter);
/// Inverse of toString ("none", "statistical", "radius"); throws stem::Error naming `where`.
OutlierFilter parseOutlierFilter(std::string_view name, std::string_view where);

/// Post-processing pipeline of the paper: voxel-grid filter, then outlier removal.
struct PriorityCloudFilterConfig {
  double voxel_leaf_m = 0.08;  ///< voxel-grid leaf (original STEM: 0.08 m); 0 disables
  OutlierFilter outlier_filter = OutlierFilter::kStatistical;  ///< the paper's choice
  int statistical_k = 10;                      ///< neighbours for the statistical filter, >= 1
  double statistical_stddev_multiplier = 2.0;  ///< threshold in standard deviations, >= 0
  double radius_m = 0.2;                       ///< radius filter (original STEM: 0.2 m)
  int radius_min_neighbours = 3;               ///< radius filter (original STEM: 3)

  void validate() const;
  /// The original STEM code: radius outlier removal (0.2 m, 3 neighbours), leaf 0.08 m.
  static PriorityCloudFilterConfig stemOriginal();
};

/// Applies the configured filters in order (voxel grid, then outliers).
map::PriorityCloud filterPriorityCloud(const map::PriorityCloud& cloud,
                                       const PriorityCloudFilterConfig& config);

}  // namespace stem::perception
