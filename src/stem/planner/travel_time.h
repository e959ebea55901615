#pragma once
// Travel-time matrix over {robot pose} + viewpoints (the paper's cost matrix, FUEL's
// ViewNode::computeCost, fuel_spec.md 4): C_ij = max(L_ij / v_max, |yaw_i - yaw_j|_wrapped /
// omega_max) with L_ij the path length on the occupancy grid (straight segment when free, else grid
// A*). Node 0 is the robot; nodes 1..n are the viewpoints in the order given to update().
//
// Incremental: path lengths between viewpoints are cached by viewpoint id; an update computes only
// the rows / columns of viewpoints not seen before (and the robot row, since the robot moved).
// Viewpoint-viewpoint lengths are computed once per pair and mirrored, so L is exactly symmetric.
// A search that failed (budget or no path) is remembered with the viewpoint and the other end's
// position, and not repeated from within retry_unreachable_after_m of it; the pair is priced
// unreachable instead.
//
// Bounded cost: the searches of one update share update_max_expansions. They run nearest first:
// the robot row by straight-line distance, within half of the budget, then the new pairs by
// straight-line distance, within the rest (at least one pair per update, so none is starved).
// Pairs beyond the budget are priced at their straight-line length, a lower bound, and searched
// in a later update (robot row: the next one). Results therefore depend on the update history
// (deterministically: budgets count node expansions, not time).
// Thread-safety: none.

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "stem/core/motion_limits.h"
#include "stem/core/pose.h"
#include "stem/map/occupancy_grid.h"
#include "stem/motion/astar.h"
#include "stem/route/cost_matrix.h"

namespace stem::planner {

struct TravelTimeConfig {
  /// v_max and omega_max price a pair (max of the two times); a_max is not used.
  MotionLimits limits;
  /// FUEL's velocity-direction term on edges leaving the robot: + w_dir * angle(v, p_j - p_0) when
  /// |v| > 1e-3 m/s. Off by default (the paper's equation has no such term).
  bool velocity_direction_term = false;
  double direction_weight_s_per_rad = 1.5;  ///< w_dir, >= 0
  /// Length assigned to pairs without a path (FUEL: 1000 m), > 0.
  double unreachable_length_m = 1000.0;
  /// A search between a viewpoint and a point p that failed (no path within the budget) is not
  /// repeated for the same viewpoint and any point within this distance of p [m]: the pair is
  /// priced unreachable directly. >= 0 (0 = always search). Bounds the cost of viewpoints beyond
  /// the search budget, which would otherwise exhaust it for the robot on every planning
  /// iteration and for every newly sampled viewpoint.
  double retry_unreachable_after_m = 1.0;
  /// Node expansions all searches of one update may use together; beyond it, pairs get their
  /// straight-line length (a lower bound) until a later update searches them. >= 1, or 0 for no
  /// limit.
  std::int64_t update_max_expansions = 0;
  /// Path search for lengths: unknown space optimistic, as FUEL's tour costs; weighted A*
  /// (heuristic weight 2: lengths at most 2x the lattice optimum, in practice within a few percent;
  /// bench_frontier: 16x faster than weight 1 in the earthquake scene). FUEL uses weight 10000.
  motion::AStarConfig astar = [] {
    motion::AStarConfig c;
    c.unknown = motion::UnknownPolicy::kOptimistic;
    c.max_expansions = 100000;
    c.heuristic_weight = 2.0;
    return c;
  }();

  /// Throws stem::Error naming TravelTimeConfig.<field>.
  void validate() const;
};

/// A node of the matrix: a viewpoint with a stable id (e.g. frontier::Viewpoint::id).
struct TravelNode {
  std::int64_t id = -1;
  Vec3 position_W = Vec3::Zero();
  double yaw_rad = 0.0;
};

class TravelTimeMatrix {
 public:
  explicit TravelTimeMatrix(const TravelTimeConfig& config = {});
  const TravelTimeConfig& config() const { return config_; }

  /// Travel time of one edge [s]: max(length / v_max, wrapped |dyaw| / omega_max).
  double travelTime(double length_m, double yaw_from_rad, double yaw_to_rad) const;

  /// Rebuilds the matrix for the robot state and the viewpoints (ids unique, positions and yaws
  /// finite; otherwise stem::Error naming the node). Cached lengths of known id pairs are reused.
  /// C(0, j) includes the velocity term when enabled; C(i, 0) = the plain time back to the robot;
  /// C(i, i) = 0. Unreachable pairs get unreachable_length_m.
  void update(const map::OccupancyGrid& grid, const Pose& robot,
              std::span<const TravelNode> viewpoints, const Vec3& robot_velocity_W = Vec3::Zero());
  /// Drops every cached length (e.g. after large map changes).
  void clearCache();

  /// (n + 1) x (n + 1) travel times [s] of the last update (row = from).
  const route::CostMatrix& costs() const { return costs_; }
  /// Path length L(i, j) [m] of the last update (node indices as in costs()).
  double pathLength(int from, int to) const;
  /// False when no path was found for (i, j) (its length is unreachable_length_m).
  bool reachable(int from, int to) const;
  /// Path searches run by the last update (robot row + new viewpoint pairs).
  int lastComputedPaths() const { return last_computed_; }
  /// Pairs the last update priced at their straight-line length because its budget was spent
  /// (each unordered pair and each robot entry counted once).
  int lastEstimatedPairs() const { return last_estimated_; }
  /// Node expansions of the last update's searches.
  std::int64_t lastExpansions() const { return last_expansions_; }

 private:
  TravelTimeConfig config_;
  motion::GridAStar astar_;
  /// Path length from a (robot or viewpoint) position to viewpoint `to` (unreachable_length_m and
  /// ok = false without a path), skipping the search when a failure of the pair from nearby is
  /// remembered; `from_id` < 0 for the robot.
  double lengthOrRememberedFailure(const map::OccupancyGrid& grid, const Vec3& from_W,
                                   std::int64_t from_id, const TravelNode& to, bool& ok);
  /// True when update_max_expansions is set and the update's searches have used `budget`.
  bool budgetSpent(std::int64_t budget) const;
  bool failedNear(std::int64_t id, const Vec3& p_W) const;
  void rememberFailure(std::int64_t id, const Vec3& p_W);

  /// Viewpoint id -> positions from which a search to or from it failed (at most a few each).
  std::unordered_map<std::int64_t, std::vector<Vec3>> failures_;
  std::vector<std::int64_t> ids_;  ///< node ids of the last update (index 0 = robot, id -1)
  std::vector<double> lengths_;    ///< (n + 1)^2 row-major path lengths
  std::vector<std::uint8_t> ok_;   ///< (n + 1)^2 reachability
  /// (n + 1)^2: 1 where the length is a straight-line estimate (not cached for the next update).
  std::vector<std::uint8_t> estimated_;
  route::CostMatrix costs_;
  int last_computed_ = 0;
  int last_estimated_ = 0;
  std::int64_t last_expansions_ = 0;
};

}  // namespace stem::planner
