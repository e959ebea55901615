#pragma once
// Ground-truth checks on a scene used by the generators and the tests: is the target visible from
// a point, is a point reachable by a sphere flying through free space, and the oracle bound of a
// search (the shortest flight to a detection for a vehicle that knows the scene).

#include <optional>

#include "stem/core/camera.h"
#include "stem/sim/scene.h"

namespace stem::sim {

/// True when a straight line from p_W reaches a sample point of any target object (its marker
/// cube centres and its triangles' centroids) without hitting other visible geometry first.
/// Rays are not limited by a camera frustum or range: this is "occluded from the start" in the
/// strongest sense. Scenes without target objects return false.
bool isTargetVisibleFrom(const Scene& scene, const Vec3& p_W);

/// True when a sphere of radius_m can move from `from_W` to within one cell of `to_W` through
/// cells (edge cell_m, 6-connected) of the exploration box whose centres are at least radius_m
/// from collision geometry.
bool isReachable(const Scene& scene, const Vec3& from_W, const Vec3& to_W, double radius_m,
                 double cell_m);

/// Parameters of oracleTargetView. Defaults: the mission's vehicle and camera (mission.h) and the
/// planner's detection threshold (LoopConfig::target_pixel_fraction).
struct OracleConfig {
  double radius_m = 0.2;  ///< vehicle sphere radius [m] (the map's obstacle inflation), >= 0
  double cell_m = 0.1;    ///< search grid cell [m] (the map resolution), > 0
  /// Only cells whose centre is this close to a target sample are rendered [m], > 0.
  double max_view_distance_m = 5.0;
  double min_fraction = 0.01;  ///< detection: target pixels / image pixels, in (0, 1]
  Vec3 camera_offset_B = Vec3(0.065, 0.0, 0.065);  ///< camera position on the body [m]
  CameraIntrinsics camera;                         ///< rendered at 1 / render_stride resolution
  int render_stride = 4;                           ///< >= 1
};

/// What oracleTargetView found.
struct OracleView {
  double path_length_m = 0.0;  ///< shortest path from the start to the view [m]
  Pose view;                   ///< body pose of the first detection (level camera)
  double fraction = 0.0;       ///< target pixel fraction rendered there
  int renders = 0;             ///< frames rendered to find it
};

/// Oracle bound of a search from `start_W`: the shortest path (26-connected cells of the
/// exploration box, Euclidean steps, a sphere of radius_m clear of collision geometry) to the
/// nearest cell from which a level camera yawed at the target's centre renders at least
/// min_fraction target pixels. Cells are tried in order of path length, only those within
/// max_view_distance_m of a target sample with a free segment to that centre. No planner can
/// detect the target after a shorter flight with this vehicle, camera and threshold (up to the
/// cell size and the render stride); path_length_m / v_max bounds the time from below. nullopt
/// when the scene has no target or no reachable cell detects it. Throws stem::Error on invalid
/// parameters.
std::optional<OracleView> oracleTargetView(const Scene& scene, const Vec3& start_W,
                                           const OracleConfig& config = {});

}  // namespace stem::sim
