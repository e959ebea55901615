#pragma once
// Object (target) viewpoints of the original STEM implementation (stem_original.md 3.5),
// re-implemented in double precision: for each semantic object (gain/object_finder.h), poses on two
// rings around it that frame the whole object in the image, scored by the diffused semantic value
// of the frontier voxels around the object that they see.
//
// One update() (the original's 20 Hz timer body), for every object whose box lies entirely inside
// the metric extent of `local_box`:
//  1. Radius: s, l = shorter / longer horizontal side of the box, h = its height;
//     r0 = max(s fx / width, h fy / height) (the distance at which the binding side fills the
//     image) + the camera's forward offset on the body (T_B_C.translation().x()) + l / 2.
//  2. Candidates: rings r0 + k ring_step_m (k < num_rings), azimuths phi_a = -pi + a 2 pi /
//     num_azimuths; body position = centroid + r (cos phi, sin phi, 0) + (0, 0, height_offset_m);
//     yaw = phi + pi (facing the object). Order: ring, then azimuth.
//  3. Admissible: inside the occupancy grid's exploration box; not inflated-occupied; no UNKNOWN
//     (or out-of-map) voxel within floor(clearance_m / resolution) voxels in x and y and
//     max(1, floor(clearance_z_m / resolution)) in z (the original: 1); z >= min_height_m; all 8
//     box corners project into the image of the camera at that pose (CameraIntrinsics::project: in
//     front of the camera and inside the pixel rectangle).
//  4. De-duplication across objects (list order): a candidate of a later object is dropped when it
//     is closer than dedup_distance_m and dedup_yaw_rad to a remaining candidate of an earlier
//     object processed in the same update().
//  5. Gain G = sum of D(v) over the frontier voxels v from the voxel containing centroid -
//     gain_half_extent_m to the one containing centroid + gain_half_extent_m (inclusive, clipped to
//     the map) whose centre is within gain_max_distance_m of the camera, projects into the image
//     and sees the camera: the voxel walk from v to the camera position (v's own voxel skipped)
//     meets no OCCUPIED, UNKNOWN or out-of-map voxel and no frontier voxel with D >
//     blocking_diffusion. Linear in D (no exp), as the original.
//  6. Keep G > min_gain, sort by G descending (ties: candidate order), the first
//     max_viewpoints_per_object per object.
// Objects outside the local bound keep the list of the last update() in which they were inside;
// lists of objects that no longer exist (absorbed by a merge) are dropped.
//
// Differences from the original, all deliberate: angles are exact multiples of 2 pi / 12 (the
// original steps by 0.5235); the image test uses the camera's principal point and rejects points
// behind the camera; the visibility ray ends at the camera (not the body) position; D is the
// stem diffusion's value, which reads 1 (not 0) for frontier voxels never diffused.
//
// Frames: world W (z up), metres, yaw about +z in (-pi, pi]; the camera pose of a viewpoint is
// T_W_B(position, yaw) * T_B_C. Thread-safety: none.

#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/grid.h"
#include "stem/core/types.h"
#include "stem/frontier/frontier_map.h"
#include "stem/gain/frontier_diffusion.h"
#include "stem/gain/object_finder.h"
#include "stem/map/occupancy_grid.h"

namespace stem::gain {

/// Parameters. Defaults: the original STEM values (stem_original.md 3.5).
struct ObjectViewpointConfig {
  int num_rings = 2;             ///< rings r0, r0 + step, ..., in [1, 10]
  double ring_step_m = 0.4;      ///< [m], > 0
  int num_azimuths = 12;         ///< samples per ring, in [1, 360]
  double height_offset_m = 0.1;  ///< viewpoint z above the object centroid [m], finite
  double clearance_m = 0.3;      ///< no unknown within this in x and y [m], >= 0
  /// ... and within max(1, floor(clearance_z_m / resolution)) voxels in z [m], >= 0 (the
  /// original probes 1 voxel; see frontier::FrontierConfig::viewpoint_clearance_z_m).
  double clearance_z_m = 0.21;
  double min_height_m = 0.3;      ///< viewpoints need z >= this [m, world], finite
  double dedup_distance_m = 0.4;  ///< cross-object duplicate distance [m], >= 0
  double dedup_yaw_rad = 0.7;     ///< ... and yaw difference [rad], in [0, pi]
  /// Half extent of the gain region around the object centroid [m], each > 0.
  Vec3 gain_half_extent_m = Vec3(1.0, 1.0, 0.5);
  double gain_max_distance_m = 3.0;   ///< frontier voxels farther from the camera do not count, > 0
  double blocking_diffusion = 1.0;    ///< frontier voxels with D > this block rays (p_min), finite
  double min_gain = 40.0;             ///< keep G > this, finite
  int max_viewpoints_per_object = 3;  ///< top-k per object, >= 1

  /// Throws stem::Error naming ObjectViewpointConfig.<field>, its value and the accepted range.
  void validate() const;
};

/// One object viewpoint: body pose and gain.
struct ObjectViewpoint {
  std::int64_t object = -1;        ///< SemanticObject::id
  Vec3 position_W = Vec3::Zero();  ///< body position [m, world]
  double yaw_rad = 0.0;            ///< body yaw, facing the object, in (-pi, pi]
  double gain = 0.0;               ///< G (sum of D), > min_gain for kept viewpoints
  int candidate = -1;              ///< index in the object's candidate order (ring, azimuth)
};

/// Counters of the last ObjectViewpointPlanner::update.
struct ObjectViewpointStats {
  int objects = 0;         ///< objects given
  int objects_inside = 0;  ///< ... inside the local bound (recomputed)
  int candidates = 0;      ///< sampled for those
  int admissible = 0;      ///< passing step 3
  int duplicates = 0;      ///< dropped by step 4
  int kept = 0;            ///< viewpoints kept (step 6) for the recomputed objects
};

class ObjectViewpointPlanner {
 public:
  /// Validates the config and the camera, and that T_B_C is finite (throws stem::Error).
  ObjectViewpointPlanner(const ObjectViewpointConfig& config, const CameraIntrinsics& camera,
                         const Transform& T_B_C);

  const ObjectViewpointConfig& config() const { return config_; }

  /// Steps 1-6 for `objects` (e.g. ObjectFinder::objects()). The occupancy grid and the diffusion
  /// must share their geometry (throws stem::Error otherwise, and for objects with a non-finite or
  /// empty box or a non-finite priority); `frontiers` must be the frontier map of `occupancy`
  /// (not checkable: FrontierMap does not expose its geometry). Returns
  /// the viewpoints of every object (also the stale lists of objects outside the bound), in object
  /// list order, best first within an object; valid until the next update().
  const std::vector<ObjectViewpoint>& update(std::span<const SemanticObject> objects,
                                             const IndexBox& local_box,
                                             const map::OccupancyGrid& occupancy,
                                             const frontier::FrontierMap& frontiers,
                                             const FrontierDiffusion& diffusion);
  /// Viewpoints of the last update().
  const std::vector<ObjectViewpoint>& viewpoints() const { return viewpoints_; }
  const ObjectViewpointStats& lastStats() const { return stats_; }

  // ---- The steps, for tests and other planners (objects are checked as in update()).
  /// Step 1 [m].
  double viewingRadius(const SemanticObject& object) const;
  /// Step 2: every candidate (gain 0), ring-major.
  std::vector<ObjectViewpoint> candidates(const SemanticObject& object) const;
  /// Step 3 for one body pose (non-finite pose: throws).
  bool isAdmissible(const map::OccupancyGrid& occupancy, const SemanticObject& object,
                    const Vec3& position_W, double yaw_rad) const;
  /// Step 5 for one body pose (non-finite pose or mismatched geometry: throws).
  double gain(const map::OccupancyGrid& occupancy, const frontier::FrontierMap& frontiers,
              const FrontierDiffusion& diffusion, const SemanticObject& object,
              const Vec3& position_W, double yaw_rad) const;
  /// Camera pose T_W_C of a body pose.
  Transform cameraPose(const Vec3& position_W, double yaw_rad) const;

 private:
  double gainUnchecked(const map::OccupancyGrid& occupancy, const frontier::FrontierMap& frontiers,
                       const FrontierDiffusion& diffusion, const SemanticObject& object,
                       const Vec3& position_W, double yaw_rad) const;
  bool admissibleUnchecked(const map::OccupancyGrid& occupancy, const SemanticObject& object,
                           const Vec3& position_W, double yaw_rad) const;

  ObjectViewpointConfig config_;
  CameraIntrinsics camera_;
  Transform T_B_C_;
  std::map<std::int64_t, std::vector<ObjectViewpoint>> lists_;  ///< per object id
  std::vector<ObjectViewpoint> viewpoints_;
  ObjectViewpointStats stats_;
};

}  // namespace stem::gain
