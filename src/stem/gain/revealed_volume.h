#pragma once
// Unknown volume a viewpoint would reveal: the volumetric information gain of next-best-view
// planning, used by the planner's expected-time route objective (SearchConfig::expected_time) to
// put the target belief of a frontier viewpoint and the belief beyond every viewpoint on one scale.
//
// Model: a level camera at position_W with yaw_rad (looking along body +x) and the horizontal and
// vertical half fields of view of `camera`. Rays on a regular grid of azimuth x elevation cells
// are marched from camera.min_range_m to camera.max_range_m in steps of half a voxel; a sample in
// an UNKNOWN voxel of the exploration box adds the volume of its spherical cell,
// r^2 cos(elevation) d_azimuth d_elevation dr. A ray stops at the first occupied voxel or when it
// leaves the exploration box; unknown voxels do not stop it (the next-best-view convention: what
// is behind unknown space may be free). The result is in m^3 and bounded by the frustum's volume.
//
// Deterministic; work O(rays * range / resolution), independent of the map size.

#include "stem/core/camera.h"
#include "stem/core/types.h"
#include "stem/map/occupancy_grid.h"

namespace stem::gain {

/// Rays per viewpoint (azimuth x elevation).
struct RevealedVolumeConfig {
  int azimuth_rays = 16;   ///< >= 1
  int elevation_rays = 8;  ///< >= 1
  /// Throws stem::Error naming RevealedVolumeConfig.<field>.
  void validate() const;
};

/// Unknown volume [m^3] of the exploration box inside the camera's view from (position_W, yaw_rad)
/// (see the file comment). position_W must be finite (throws stem::Error); a camera outside the
/// exploration box still counts what its rays meet inside it.
double revealedUnknownVolume(const map::OccupancyGrid& grid, const CameraIntrinsics& camera,
                             const Vec3& position_W, double yaw_rad,
                             const RevealedVolumeConfig& config = {});

/// Unknown volume [m^3] of the exploration box: (voxels - known voxels) * voxel volume.
double unknownVolume(const map::OccupancyGrid& grid);

}  // namespace stem::gain
