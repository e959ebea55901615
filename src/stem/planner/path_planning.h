#pragma once
// The executable path of the search loop: grid A* with unknown space blocked from the start to a
// goal, shortened by FUEL's rules (fuel_spec.md 5.5) and truncated to max_plan_length_m.

#include <optional>
#include <vector>

#include "stem/map/occupancy_grid.h"
#include "stem/motion/astar.h"
#include "stem/planner/planner_config.h"

namespace stem::planner {

/// Waypoints after `from_W` (excluded) towards `to_W`, through known free, non-inflated space
/// inside the exploration box, ending at `to_W` or where the path reaches max_plan_length_m.
/// A start voxel that is not traversable (the vehicle's own voxel can still be unknown, or it
/// drifted into the inflation margin) is left towards the nearest traversable voxel within
/// two voxels. nullopt when there is no path within the search budget.
std::optional<std::vector<Vec3>> executablePath(const OccupancyGrid& grid, motion::GridAStar& astar,
                                                const Vec3& from_W, const Vec3& to_W,
                                                const PathSearchConfig& config);

/// True when the segment crosses only traversable voxels (known free, not inflated, in the box).
bool isExecutableSegment(const OccupancyGrid& grid, const Vec3& a_W, const Vec3& b_W);

}  // namespace stem::planner
