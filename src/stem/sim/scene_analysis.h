#pragma once
// Ground-truth checks on a scene used by the generators and the tests: is the target visible from
// a point, is a point reachable by a sphere flying through free space.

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

}  // namespace stem::sim
