#pragma once
// Configuration of the whole search planner and the five methods of the paper. A method is a
// complete PlannerConfig; the presets live in config/<method>.yaml (the files are the reference,
// the code only knows how to read them) and `--config FILE` overrides any subset of keys.
//
// YAML layout (every key optional; unknown keys are errors naming the file and key):
//
//   base: stem                    # optional: start from another method (name or relative file)
//   method: stem                  # name reported in summaries
//   route: {solver: lns, objective: wmlp, max_rounds: 100}
//   map: {resolution_m: 0.1, inflation_radius_m: 0.2, ...}         # map::OccupancyConfig
//   priority: {alpha: 0.9, p_max: 8}                               # map::PriorityConfig
//   perception: {voxel_leaf_m: 0.08, outlier_filter: statistical}  # PriorityCloudFilterConfig
//   frontier: {min_cluster_size: 0, min_coverage: 1, downsample: true, ...}  # FrontierConfig
//   gain: {sigma_voxels: 2, window: 5, gamma: 4, min_gain: 10}     # GainConfig
//   motion: {max_speed_m_s: 0.5, max_acceleration_m_s2: 0.5, max_yaw_rate_rad_s: 0.7}
//   loop: {target_pixel_fraction: 0.01, no_frontier_iterations: 10, ...}  # LoopConfig
//   search: {semantic_range_m: 6, fallback_to_any_gain: true}               # SearchConfig
//   per_scene: {cave: {gain: {min_gain: 0}}}   # overrides applied when running that scene
//
// docs/parameters.md lists every key with its unit, default and accepted range.

#include <cstdint>
#include <string>
#include <vector>

#include "stem/core/config.h"
#include "stem/frontier/frontier_map.h"
#include "stem/gain/semantic_gain.h"
#include "stem/gain/target_sightings.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/priority_grid.h"
#include "stem/motion/trajectory.h"
#include "stem/perception/priority_cloud.h"
#include "stem/route/problem.h"
#include "stem/route/solver.h"

namespace stem::planner {

/// Route stage: which solver orders the planner nodes and under which objective.
struct RouteStageConfig {
  route::SolverType solver = route::SolverType::kLns;
  route::Objective objective = route::Objective::kWmlp;
  route::StopCondition stop;  ///< paper: 100 LNS rounds
  route::RouteSolverConfig solvers;
  /// Warm start the LNS from the previous iteration's tour (route::RouteProblem::initial_order):
  /// viewpoints still present keep their order, new ones are inserted by cheapest insertion.
  /// On by default for every method whose route is an LNS (issue 15: the same tours in fewer
  /// rounds); false starts every iteration cold, from cheapest insertion (the paper).
  bool warm_start = true;
  void validate() const;
};

/// Grid path search for execution (unknown space blocked) and for travel-time estimates.
struct PathSearchConfig {
  /// Longest path a single plan follows before replanning (FUEL 5 m) [m].
  double max_plan_length_m = 5.0;
  /// Expansion budget of one executable-path A* search (nodes); the search fails beyond it.
  int max_expansions = 50000;
  /// Node expansions the executable-path searches of one planning iteration may use together:
  /// once spent, no further goal of the tour is tried in that iteration (the goals tried and
  /// failed are marked unreachable as usual). Bounds an iteration whose first goals all fail.
  /// 0 = no limit (up to 4 goals).
  int plan_max_expansions = 100000;
  /// When an executable-path search on the map's lattice runs out of max_expansions, it is
  /// repeated with the same budget on a lattice of this step (voxels; every voxel a step passes is
  /// traversable under the same unknown-space rule, so the path stays executable), which reaches
  /// about step^3 times the volume. Without it a goal farther than the budget reaches counts as
  /// unreachable, and on a large map a vehicle far from every remaining frontier ends the mission
  /// "complete" (docs/benchmarks.md, office-gen). 0 = off; else 2..8.
  int coarse_fallback_lattice_step = 4;
  /// Expansion budget of one travel-time A* search; a pair beyond it counts as unreachable
  /// (1000 m), as FUEL's 1 ms budget does. Bounds the route stage in large maps.
  int travel_time_max_expansions = 10000;
  /// Lattice step of the travel-time A* in voxels (motion::AStarConfig::lattice_step): 1 = the
  /// map's lattice; 4 = FUEL's 0.4 m tour-cost lattice at 0.1 m voxels, 64x fewer nodes per volume.
  int travel_time_lattice_step = 4;
  /// Node expansions all travel-time searches of one planning iteration may use together; pairs
  /// beyond it get their straight-line length until a later iteration searches them
  /// (TravelTimeConfig::update_max_expansions). 0 = no limit.
  int travel_time_update_expansions = 20000;
  /// Both searches first search backwards from the goal with this budget, so a goal walled in a
  /// small pocket fails fast instead of exhausting the budget (motion::AStarConfig); 0 = off.
  int pocket_check_expansions = 1000;
  /// A failed travel-time search (robot or viewpoint to viewpoint) is not repeated from within
  /// this distance of its start [m] (TravelTimeConfig::retry_unreachable_after_m).
  double travel_time_retry_after_m = 1.0;
  /// Travel-time estimates treat unknown space as free (FUEL's optimistic cost search).
  bool optimistic_costs = true;
  /// Executed paths keep the vehicle radius (map.inflation_radius_m) from unknown space where
  /// such a path exists, else they only avoid unknown space itself (planner::executablePath).
  /// Only occupied voxels inflate, so without it a surface hidden in unknown space can lie within
  /// the radius of a known-free path (the cave-gen contact of issue 14). FUEL keeps this
  /// clearance as a trajectory cost (its distance field treats unknown as an obstacle). Sets the
  /// map's map::OccupancyConfig::track_unknown_clearance (the counts it needs).
  bool clear_of_unknown = true;
  void validate() const;
};

/// The search loop: replanning triggers (FUEL's FSM, fuel_spec.md 5.7) and termination (paper).
struct LoopConfig {
  /// lambda_min: the target is found when its segmented pixel fraction reaches this.
  double target_pixel_fraction = 0.01;
  /// Exploration is complete after this many consecutive planning iterations without a planner
  /// node (no cluster >= F_min with a viewpoint of gain >= I_min).
  int no_frontier_iterations = 10;
  /// Exploration is also complete after this many consecutive planning iterations that adopt no
  /// plan (no node, or no node reachable), spanning at least unreachable_retry_s: the frontiers
  /// left are out of reach. Iterations whose failed path searches ran out of their budget (the
  /// goal may be reachable) are not counted, and do not interrupt the count. An unreachable cluster
  /// comes back every unreachable_retry_s, which resets no_frontier_iterations' count but not this
  /// one. >= 1.
  int max_unplanned_iterations = 30;
  bool stop_on_target = false;
  /// False: the target is never declared found (an exploration-only mission: the planner explores
  /// until complete; the target label keeps its priority). Set by the mission, not by a method.
  bool detect_target = true;
  /// Replan when less than this much of the trajectory is left [s].
  double replan_remaining_s = 0.5;
  /// Replan periodically after this long on one trajectory [s].
  double replan_period_s = 1.5;
  /// Replan when the goal's cluster vanished or changed, once the trajectory is this old [s].
  double goal_change_min_age_s = 0.5;
  /// New plans start from the current trajectory this far ahead [s].
  double start_horizon_s = 0.2;
  /// The current trajectory is checked against the map this far ahead for collisions [m].
  double collision_check_distance_m = 6.0;
  /// When there is no reachable node, the vehicle turns in place by this angle to observe [rad].
  double observe_turn_rad = kPi / 2;
  /// A cluster whose viewpoint could not be reached is skipped for this long, then retried (the
  /// map around it has usually changed by then) [s]; > 0.
  double unreachable_retry_s = 10.0;
  /// Input checks (issue 14): a frame whose body pose moved more than max_pose_jump_m + 2 v_max dt
  /// or turned more than max_yaw_jump_rad + 2 omega_max dt since the previous frame (dt apart) is a
  /// pose jump: it is not integrated (its pose is not trusted); the next frame consistent with it
  /// is (a relocalisation is accepted one frame later) [m], [rad]; > 0.
  double max_pose_jump_m = 0.5;
  double max_yaw_jump_rad = 0.5;
  void validate() const;
};

/// Search strategy switches of issue 13 (docs/results.md); every one is off in `stem-paper`.
struct SearchConfig {
  /// Semantic range [m]: labelled pixels up to this depth update the priority map, beyond the
  /// occupancy map's max_ray_length_m (those far points are written without the occupied-voxel
  /// rule: their surfaces are not in the occupancy map yet). 0 = the map's range.
  double semantic_range_m = 0.0;
  /// Search-aware termination: while the target is not found and no viewpoint passes I_min, plan
  /// over the best viewpoint of every cluster with any gain (I_min 0) before counting towards
  /// exploration complete.
  bool fallback_to_any_gain = false;
  /// Once the target is found there is nothing left to search: the route switches to the
  /// coverage objective (shortest open path, route::Objective::kTspOpen) to finish exploring, and
  /// belief gains become coverage counts (gain::SemanticGain::resolveTarget), so I_min counts
  /// frontier cells as in FUEL.
  bool coverage_after_target = false;
  /// The original code's object mode (stem_original.md 3.4-3.6): semantic objects are clustered
  /// from the priority map and, while any of them has admissible viewpoints with G > 40, the route
  /// plans over those object viewpoints only (frontier viewpoints are ignored that iteration).
  bool object_viewpoints = false;
  /// FUEL's local refinement of the tour's first clusters (fuel_spec.md 5.4; the original code
  /// applies it to the WMLP tour, stem_original.md 4.4): the goal is the refined viewpoint of the
  /// first cluster.
  bool local_refinement = false;
  /// Expected-time route objective (issue 13): the WMLP weights become the target belief each
  /// node would reveal, on one scale with the belief beyond every node, which becomes the weight
  /// of the path's end (route::RouteProblem::end_weight). The uniform prior is spread over the
  /// exploration box's unknown volume (a node gets the unknown volume its viewpoint sees,
  /// gain/revealed_volume.h), the clue part M over the nodes by their clue evidence (clue_field.h).
  /// The tour then minimises a lower bound of the expected time to find the target: whatever lies
  /// beyond the current frontiers is found no earlier than the end of the tour. Needs
  /// gain.weighting belief and route.objective wmlp.
  bool expected_time = false;
  /// Target sightings (issue 13, gain/target_sightings.h): target pixels in a frame that does not
  /// detect the target open a sighting; its viewpoint, which looks straight at it from close by,
  /// joins the route with the belief `sighting.belief` of the whole search, until the vehicle has
  /// looked at it closely.
  bool target_sightings = false;
  gain::TargetSightingConfig sighting;
  void validate() const;
};

struct PlannerConfig {
  std::string method = "stem";
  map::OccupancyConfig map;
  map::PriorityConfig priority;
  perception::PriorityCloudFilterConfig perception;
  frontier::FrontierConfig frontier;
  gain::GainConfig gain;
  RouteStageConfig route;
  PathSearchConfig path;
  motion::TrajectoryConfig motion;
  LoopConfig loop;
  SearchConfig search;

  /// Validates every part; also the cross-field rules (p_max of priority and diffusion agree,
  /// the frontier's coverage filter does not exceed I_min, the semantic range is 0 or reaches at
  /// least the map's range, the expected-time objective has the belief and the WMLP).
  void validate() const;
};

/// Names of the built-in methods: stem, fuel-original, fuel-complete, greedy, tsp.
std::vector<std::string> methodNames();
/// Directory holding the method presets: $STEM_CONFIG_DIR when set, else dataDirectory()/config
/// (stem/core/paths.h: the source tree for a build-tree binary, <prefix>/share/stem installed).
std::string configDirectory();
/// Loads a built-in method by name (config/<name>.yaml) or a YAML file by path, then applies the
/// per_scene overrides of `scene_name`. Throws stem::Error naming the method/file and key.
PlannerConfig loadMethod(const std::string& name_or_file, const std::string& scene_name = "");
/// Applies the keys of a YAML file on top of `config` (the --config overrides).
void applyOverridesFile(PlannerConfig& config, const std::string& path,
                        const std::string& scene_name = "");
/// Applies a parsed document (for tests and embedded configs).
void applyOverrides(PlannerConfig& config, ConfigNode& root, const std::string& scene_name = "");

/// `config` for images already sampled at 1/stride: map.pixel_skip / stride (at least 1) and the
/// border margin rounded up to whole small pixels, so the same rays are integrated.
PlannerConfig configForImageStride(const PlannerConfig& config, int stride);

}  // namespace stem::planner
