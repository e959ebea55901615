#pragma once
// FUEL's local refinement of the first clusters of a tour (fuel_spec.md 5.2 b-d, 5.4, 2.10), as the
// original STEM implementation applies it to the WMLP tour (stem_original.md 3.6, 4.4): a pure
// function over plain structs.
//
//  1. Window: walk the tour's clusters in order, taking them while fewer than
//     min(tour size, max_clusters) are taken; stop right after taking a cluster whose top viewpoint
//     is farther than radius_m from the start, once at least 2 are taken. The top viewpoint of a
//     cluster is its best viewpoint (by gain) at least min_distance_m from the start, else its
//     best.
//  2. Candidates of each window cluster (FUEL's getViewpointsInfo): its viewpoints by gain
//     descending (ties: input order), stopping at the first one (after the best) whose gain <=
//     max_decay * best gain, skipping those closer than min_distance_m to the start, at most
//     max_viewpoints; if the distance filter leaves none, the same without it.
//  3. Layered graph: layer 0 = the start, layer k = the candidates of window cluster k; the LAST
//     layer keeps only its first candidate. Edges between consecutive layers cost the travel time
//     max(length / max_speed_m_s (+ the velocity-direction term on start edges, when enabled),
//     wrapped |dyaw| / max_yaw_rate_rad_s), with length = straight-line distance or a caller's
//     path-length function. The shortest path through the layers (an exact dynamic programme over
//     the DAG, equal to FUEL's Dijkstra; ties: the lower candidate index) gives one viewpoint per
//     window cluster; the first is the next goal.
//  A tour of exactly one cluster uses FUEL's single-cluster rule instead: the candidate of step 2
//  with the smallest start-edge cost.
//
// Units: metres, seconds, radians; world frame W; yaw in any finite value (differences are
// wrapped).

#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "stem/core/motion_limits.h"
#include "stem/core/types.h"

namespace stem::route {

/// One candidate viewpoint of a cluster.
struct RefinementViewpoint {
  Vec3 position_W = Vec3::Zero();  ///< [m, world]
  double yaw_rad = 0.0;            ///< [rad]
  double gain = 0.0;               ///< information gain, finite and >= 0 (any unit)
};

/// One cluster of the tour with its viewpoints (any order; sorted by gain internally).
struct RefinementCluster {
  std::vector<RefinementViewpoint> viewpoints;  ///< non-empty
};

/// The robot state the tour starts from.
struct RefinementStart {
  Vec3 position_W = Vec3::Zero();  ///< [m, world]
  double yaw_rad = 0.0;            ///< [rad]
  Vec3 velocity_W = Vec3::Zero();  ///< [m/s, world]; used by the velocity-direction term only
};

/// Parameters. Defaults: the original STEM values (stem_original.md 4.4, 8.2; fuel_spec.md 5.1).
struct LocalRefinementConfig {
  int max_clusters = 7;         ///< refined_num, >= 1
  double radius_m = 3.0;        ///< refined_radius [m], > 0 (FUEL 5.0)
  int max_viewpoints = 15;      ///< top_view_num, >= 1
  double max_decay = 0.8;       ///< candidates need gain > max_decay * best, in [0, 1]
  double min_distance_m = 0.5;  ///< min_candidate_dist [m], >= 0 (FUEL 0.75)
  /// v_max and omega_max price a move (max of the two times); a_max is not used.
  MotionLimits limits;
  /// FUEL's + w_dir * angle(v, p_j - p_0) on edges leaving the start when |v| > 1e-3 m/s. Off by
  /// default, as planner::TravelTimeConfig.
  bool velocity_direction_term = false;
  double direction_weight_s_per_rad = 1.5;  ///< w_dir [s/rad], >= 0

  /// Throws stem::Error naming LocalRefinementConfig.<field>, its value and the accepted range.
  void validate() const;
};

/// Path length between two positions [m] (finite, >= 0; e.g. an A* length). Empty = straight line.
using PathLengthFn = std::function<double(const Vec3& from_W, const Vec3& to_W)>;

enum class RefinementStatus {
  kRefined,        ///< layered shortest path over the window (tour of >= 2 clusters)
  kSingleCluster,  ///< one-cluster tour: cheapest candidate from the start
};
std::string_view toString(RefinementStatus status);

struct RefinementResult {
  RefinementStatus status = RefinementStatus::kRefined;
  /// Window size K (the first K clusters of the tour were refined).
  int window = 0;
  /// Candidate viewpoints of each window cluster (indices into its input `viewpoints`), in the
  /// order they form the layer; the last layer holds one (kRefined).
  std::vector<std::vector<int>> candidates;
  /// The chosen viewpoint of each window cluster (index into its input `viewpoints`), size K.
  std::vector<int> chosen;
  /// Travel time of the chosen path through the layers [s] (kSingleCluster: of the start edge).
  double cost_s = 0.0;
  /// The next goal: the chosen viewpoint of the tour's first cluster.
  RefinementViewpoint goal;
};

/// Travel time of one edge [s]: max(length / v_max + direction term, wrapped |dyaw| / omega_max);
/// the direction term only when `velocity_W` is given, the term is enabled and |v| > 1e-3.
double refinementEdgeCost(const LocalRefinementConfig& config, const Vec3& from_W,
                          double from_yaw_rad, const Vec3& to_W, double to_yaw_rad, double length_m,
                          const Vec3& velocity_W = Vec3::Zero());

/// Refines the first clusters of `tour` (clusters in visiting order). Throws stem::Error for a bad
/// config, an empty tour, a cluster without viewpoints, a non-finite start, position, yaw or gain,
/// a negative gain, or a path length that is negative or non-finite (naming the cluster and
/// viewpoint).
RefinementResult refineLocalTour(const RefinementStart& start,
                                 std::span<const RefinementCluster> tour,
                                 const LocalRefinementConfig& config = {},
                                 const PathLengthFn& path_length = {});

}  // namespace stem::route
