#pragma once
// The executable path of the search loop: grid A* with unknown space blocked from the start to a
// goal (first keeping the vehicle radius from unknown space, PathSearchConfig::clear_of_unknown),
// shortened by FUEL's rules (fuel_spec.md 5.5) and truncated to max_plan_length_m.

#include <optional>
#include <vector>

#include "stem/map/occupancy_grid.h"
#include "stem/motion/astar.h"
#include "stem/planner/planner_config.h"

namespace stem::planner {

/// A path to execute and the rule its voxels satisfy.
struct ExecutablePath {
  std::vector<Vec3> waypoints_W;  ///< after the start (excluded), world frame [m]
  /// kClear when every voxel keeps the vehicle radius from unknown space, else kBlocked.
  motion::UnknownPolicy unknown = motion::UnknownPolicy::kBlocked;
};

/// Waypoints after `from_W` (excluded) towards `to_W`, through known free, non-inflated space
/// inside the exploration box, ending at `to_W` or where the path reaches max_plan_length_m.
/// With config.clear_of_unknown the search first keeps every voxel of the path the vehicle radius
/// from unknown space (UnknownPolicy::kClear); only when no such path exists (the start or goal
/// lies near unknown, a corridor is partly unseen) is unknown space merely blocked.
/// A start voxel that is not traversable (the vehicle's own voxel can still be unknown, or it
/// drifted into the inflation margin) is left towards the nearest traversable voxel within
/// two voxels. nullopt when there is no path within the search budget. When `coarse` is given
/// (a GridAStar on a coarser lattice, PathSearchConfig::coarse_fallback_lattice_step), a search
/// that ran out of its budget on the map's lattice is repeated on it. When no path is returned
/// and `out_of_budget` is given, it tells whether the last search ran out of its budget (the goal
/// may still be reachable) rather than exhausting the reachable space.
std::optional<ExecutablePath> executablePath(const map::OccupancyGrid& grid,
                                             motion::GridAStar& astar, const Vec3& from_W,
                                             const Vec3& to_W, const PathSearchConfig& config,
                                             motion::GridAStar* coarse = nullptr,
                                             bool* out_of_budget = nullptr);

/// True when the segment crosses only traversable voxels under `unknown` (known free, not
/// inflated, in the box; kClear: also not near unknown).
bool isExecutableSegment(const map::OccupancyGrid& grid, const Vec3& a_W, const Vec3& b_W,
                         motion::UnknownPolicy unknown = motion::UnknownPolicy::kBlocked);

}  // namespace stem::planner
