#pragma once
// Path shortening of a grid path (FUEL's rule, fuel_spec.md 5.5 step 3, re-implemented): drop
// intermediate points whose neighbours can be joined by a free straight segment, but never let a
// kept segment exceed max_segment_m.

#include <span>
#include <vector>

#include "stem/map/occupancy_grid.h"
#include "stem/motion/astar.h"

namespace stem::motion {

struct ShorteningConfig {
  double max_segment_m = 3.0;  ///< a point farther than this from the last kept one is kept [m]
  UnknownPolicy unknown = UnknownPolicy::kBlocked;
  bool confine_to_exploration_box = true;
  /// Throws stem::Error naming ShorteningConfig.<field>.
  void validate() const;
};

/// Keeps path[0]; for i = 1 .. n-2 keeps path[i] when it is more than max_segment_m from the last
/// kept point, or when the segment from the last kept point to path[i + 1] is not traversable;
/// appends path[n-1]; if only two points remain, inserts their midpoint (at least 3 waypoints,
/// as FUEL). Paths with fewer than 2 points are returned unchanged.
std::vector<Vec3> shortenPath(const map::OccupancyGrid& grid, std::span<const Vec3> path_W,
                              const ShorteningConfig& config = {});

}  // namespace stem::motion
