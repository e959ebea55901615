#pragma once
// Target sightings (planner SearchConfig::target_sightings, issue 13). Target-labelled pixels in a
// frame that does not detect the target (fewer than LoopConfig::target_pixel_fraction of the image:
// far, at the image border or mostly hidden behind an obstacle) are the strongest clue there is:
// under a segmentation that is right most of the time, the target is at that spot with a
// probability close to 1. Each open sighting gets one viewpoint that looks straight at it from a
// short distance; the planner gives that node the belief `belief` of the whole search (the rest
// keeps 1 - belief), so the route goes there first unless the detour is long.
//
// observe() (every frame with a usable label image, before the target is detected):
//  1. Points: target pixels with a finite depth in [camera min range, range_m], back-projected to
//     the world frame. A frame with fewer than min_pixels of them adds nothing.
//  2. The frame's centroid c of those points joins the first open sighting within merge_radius_m
//     (point-count-weighted mean position); otherwise it opens a new sighting, unless a closed one
//     lies within merge_radius_m (a spot looked at closely is not chased again).
//  3. Every open sighting is closed when this frame looked at it closely without detecting the
//     target: the camera is within close_range_m of it and sees it, i.e. one of its voxels (the map
//     voxels its target points fell into; 16 of them, evenly spread) projects into the image
//     (image_margin from the borders) and the ray to it meets no OCCUPIED voxel before a voxel of
//     the sighting (a wall in front of the person blocks, the person itself does not). Sightings
//     also close after max_age_s open. The planner postpones a sighting whose viewpoint it cannot
//     reach (postpone()).
//
// viewpoint(): body positions on rings of radius ring_radii_m around the sighting, num_azimuths per
// ring, at the sighting's height + height_offsets_m; yaw faces the sighting. Admissible: the
// frontier map's viewpoint test (free, known, clearance; frontier::FrontierMap::
// isAdmissibleViewpoint) and the camera at that pose seeing the sighting as in 3., with UNKNOWN
// voxels blocking too, or, when no candidate does, with only OCCUPIED ones blocking. The innermost
// ring with an admissible candidate wins, on it the candidate nearest to `from_W` (ties: height,
// azimuth order). The rings lie within close_range_m, so arriving at the viewpoint closes the
// sighting when the target is still not detected there.
//
// Frames: world W (z up), metres; camera optical frame C. Deterministic (list order, no hashing).
// Thread-safety: none; owned and driven by the planning loop.

#include <limits>
#include <optional>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/image.h"
#include "stem/core/labels.h"
#include "stem/core/types.h"
#include "stem/frontier/frontier_map.h"
#include "stem/map/occupancy_grid.h"

namespace stem::gain {

/// Parameters (stem's own, issue 13; no counterpart in the paper or the original code).
struct TargetSightingConfig {
  /// Target probability of an open sighting, in (0, 1): its node weighs belief / (1 - belief)
  /// times all other route weights together.
  double belief = 0.9;
  int min_pixels = 1;           ///< target pixels with depth a frame needs, >= 1
  double range_m = 6.0;         ///< target pixels farther than this [m] are ignored, > 0
  double merge_radius_m = 1.0;  ///< same sighting within this [m], > 0
  double close_range_m = 1.6;   ///< "looked at closely" [m], > 0
  double max_age_s = 60.0;      ///< open sightings close after this [s], > 0
  /// A sighting without an admissible viewpoint lends its belief to the planner node nearest to it
  /// within this distance [m], > 0 (the planner's SearchConfig::target_sightings).
  double approach_radius_m = 6.0;
  std::vector<double> ring_radii_m{1.0, 1.5};           ///< each in (0, close_range_m]
  std::vector<double> height_offsets_m{0.3, 0.0, 0.6};  ///< above the sighting [m], finite
  int num_azimuths = 12;                                ///< per ring, in [1, 360]
  /// "Projects into the image" keeps this fraction of the width and height free at each border,
  /// in [0, 0.5).
  double image_margin = 0.1;

  /// Throws stem::Error naming TargetSightingConfig.<field>, its value and the accepted range.
  void validate() const;
};

struct TargetSighting {
  int id = -1;                     ///< increasing in opening order
  Vec3 position_W = Vec3::Zero();  ///< mean of the target points [m, world]
  int points = 0;                  ///< target points merged into it
  /// Map voxels the target points fell into, ascending (the target's seen surface).
  std::vector<VoxelAddress> voxels;
  double opened_s = 0.0;  ///< time of the first frame [s]
  bool open = true;
  /// The planner skips the sighting until this time [s] (its viewpoint could not be reached).
  double postponed_until_s = -std::numeric_limits<double>::infinity();
};

/// A viewpoint that looks at one sighting.
struct SightingViewpoint {
  int sighting = -1;  ///< TargetSighting::id
  Vec3 position_W = Vec3::Zero();
  double yaw_rad = 0.0;  ///< in (-pi, pi]
};

class TargetSightings {
 public:
  /// `camera` and `T_B_C` are the planner's camera and its mount on the body.
  TargetSightings(const TargetSightingConfig& config, const CameraIntrinsics& camera,
                  const Transform& T_B_C);

  /// One frame (see the file comment): depth and labels of `camera`'s size, `target` the
  /// segmentation value of the target label, `T_W_C` the camera pose at time t_s.
  void observe(const DepthImage& depth, const LabelImage& labels, SegmentationValue target,
               const Transform& T_W_C, double t_s, const map::OccupancyGrid& grid);
  /// The viewpoint of open sighting `id` nearest to `from_W`; nullopt when none is admissible.
  std::optional<SightingViewpoint> viewpoint(int id, const map::OccupancyGrid& grid,
                                             const frontier::FrontierMap& frontiers,
                                             const Vec3& from_W) const;
  /// Postpones sighting `id` until `until_s` (its viewpoint could not be reached). Unknown ids
  /// are ignored.
  void postpone(int id, double until_s);

  /// Every sighting so far, open and closed, in opening order.
  const std::vector<TargetSighting>& sightings() const { return sightings_; }
  const TargetSightingConfig& config() const { return config_; }

 private:
  /// Rays to this many of a sighting's voxels, evenly spread, decide whether a pose sees it.
  static constexpr std::size_t kLineOfSightSamples = 16;
  /// True when p_W projects into the image of the camera at T_W_C, image_margin from the borders.
  bool inImage(const Transform& T_W_C, const Vec3& p_W) const;
  /// True when the camera at T_W_C sees one of the sampled voxels of `sighting`: in the image, and
  /// the ray to it (blocked by `rule`) meets no voxel before a voxel of the sighting.
  bool seesTarget(const map::OccupancyGrid& grid, const Transform& T_W_C,
                  const TargetSighting& sighting, map::RayBlocking rule) const;

  TargetSightingConfig config_;
  CameraIntrinsics camera_;
  Transform T_B_C_;
  std::vector<TargetSighting> sightings_;
};

}  // namespace stem::gain
