#include "stem/planner/path_planning.h"

#include "stem/motion/path_shortening.h"

namespace stem::planner {

namespace {

/// Cuts the polyline `path` (path[0] = start) at arc length `max_length` (interpolating the last
/// segment) and returns the points after the start.
std::vector<Vec3> truncated(const std::vector<Vec3>& path, double max_length) {
  std::vector<Vec3> out;
  double travelled = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double step = (path[i] - path[i - 1]).norm();
    if (travelled + step >= max_length) {
      const double f = step > 0 ? (max_length - travelled) / step : 0.0;
      out.push_back(path[i - 1] + f * (path[i] - path[i - 1]));
      return out;
    }
    travelled += step;
    out.push_back(path[i]);
  }
  return out;
}

/// Nearest traversable voxel centre to p_W within `radius` voxels (Chebyshev), nearest first.
std::optional<Vec3> nearestTraversable(const map::OccupancyGrid& grid, const Vec3& p_W, int radius,
                                       motion::UnknownPolicy unknown) {
  const GridGeometry& g = grid.geometry();
  const Index3 c = g.positionToIndex(p_W);
  std::optional<Vec3> best;
  double best_distance = 0.0;
  for (int dx = -radius; dx <= radius; ++dx) {
    for (int dy = -radius; dy <= radius; ++dy) {
      for (int dz = -radius; dz <= radius; ++dz) {
        const Index3 i = c + Index3(dx, dy, dz);
        if (!motion::isTraversable(grid, i, unknown, true)) continue;
        const Vec3 centre = g.indexToPosition(i);
        const double d = (centre - p_W).squaredNorm();
        if (!best || d < best_distance) {
          best = centre;
          best_distance = d;
        }
      }
    }
  }
  return best;
}

/// executablePath under one unknown-space rule.
std::optional<std::vector<Vec3>> pathUnder(const map::OccupancyGrid& grid, motion::GridAStar& astar,
                                           const Vec3& from_W, const Vec3& to_W,
                                           const PathSearchConfig& config,
                                           motion::UnknownPolicy unknown, motion::GridAStar* coarse,
                                           bool& out_of_budget) {
  out_of_budget = false;
  motion::PathResult result = astar.search(grid, from_W, to_W, unknown);
  Vec3 start = from_W;
  std::vector<Vec3> prefix;
  if (result.status == motion::PathStatus::kStartBlocked) {
    const std::optional<Vec3> exit = nearestTraversable(grid, from_W, 2, unknown);
    if (!exit) return std::nullopt;
    prefix.push_back(*exit);
    start = *exit;
    result = astar.search(grid, start, to_W, unknown);
  }
  if (result.status == motion::PathStatus::kBudgetExhausted && coarse != nullptr) {
    result = coarse->search(grid, start, to_W, unknown);
  }
  out_of_budget = result.status == motion::PathStatus::kBudgetExhausted;
  if (!result.ok()) return std::nullopt;
  motion::ShorteningConfig shortening;
  shortening.unknown = unknown;
  const std::vector<Vec3> shortened = motion::shortenPath(grid, result.path_W, shortening);
  std::vector<Vec3> path{from_W};
  path.insert(path.end(), prefix.begin(), prefix.end());
  path.insert(path.end(), shortened.begin() + 1, shortened.end());
  std::vector<Vec3> waypoints = truncated(path, config.max_plan_length_m);
  if (waypoints.empty()) return std::nullopt;
  return waypoints;
}

}  // namespace

bool isExecutableSegment(const map::OccupancyGrid& grid, const Vec3& a_W, const Vec3& b_W,
                         motion::UnknownPolicy unknown) {
  return motion::isSegmentTraversable(grid, a_W, b_W, unknown, true);
}

std::optional<ExecutablePath> executablePath(const map::OccupancyGrid& grid,
                                             motion::GridAStar& astar, const Vec3& from_W,
                                             const Vec3& to_W, const PathSearchConfig& config,
                                             motion::GridAStar* coarse, bool* out_of_budget) {
  using motion::UnknownPolicy;
  bool budget = false;
  if (config.clear_of_unknown) {
    if (auto clear =
            pathUnder(grid, astar, from_W, to_W, config, UnknownPolicy::kClear, coarse, budget)) {
      return ExecutablePath{std::move(*clear), UnknownPolicy::kClear};
    }
  }
  // kBlocked traverses a superset of kClear's voxels: its verdict is the one reported.
  auto blocked =
      pathUnder(grid, astar, from_W, to_W, config, UnknownPolicy::kBlocked, coarse, budget);
  if (out_of_budget != nullptr) *out_of_budget = !blocked && budget;
  if (blocked) return ExecutablePath{std::move(*blocked), UnknownPolicy::kBlocked};
  return std::nullopt;
}

}  // namespace stem::planner
