#pragma once
// SearchPlanner: the middleware-free search loop of STEM (ARCHITECTURE.md step 6). It owns the
// maps, the frontier structure, the semantic gain, the route solver and the local motion, and turns
// sensor frames into a trajectory. The same object runs in the simulator (stem::mission), in tests
// and behind a robot middleware.
//
//   SearchPlanner planner(config, map_bounds, exploration_box, camera, T_B_C, priorities, seed);
//   for each sensor frame:
//     planner.processFrame(frame);              // maps + frontiers, replans on the FSM triggers
//     follow planner.trajectory();              // absolute times, same clock as the frames
//
// Each planning iteration: gains (diffusion + viewpoint evaluation, I_min filter) -> travel-time
// matrix over {start} + nodes -> route (WMLP / TSP / greedy) -> A* to the first node (unknown
// space blocked), shortened and truncated to max_plan_length_m -> time-parameterised trajectory,
// re-checked against the inflated map. Replanning triggers (fuel_spec.md 5.7): little trajectory
// left, periodic, the goal's cluster vanished, a predicted collision; plans start from the current
// trajectory start_horizon_s ahead so velocity stays continuous.
//
// Failure handling: a node whose viewpoint cannot be reached is skipped for
// LoopConfig::unreachable_retry_s (or the life of its cluster, if shorter); with no reachable node
// the vehicle turns in place to observe; the planner never commands a trajectory through occupied,
// inflated or unknown space (it hovers instead).
//
// Thread-safety: none; one thread drives one planner. Deterministic for a given seed.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/image.h"
#include "stem/core/pose.h"
#include "stem/frontier/frontier_map.h"
#include "stem/gain/object_finder.h"
#include "stem/gain/object_viewpoints.h"
#include "stem/gain/semantic_gain.h"
#include "stem/gain/target_sightings.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/priority_grid.h"
#include "stem/motion/astar.h"
#include "stem/motion/fly_through.h"
#include "stem/motion/trajectory.h"
#include "stem/planner/planner_config.h"
#include "stem/planner/travel_time.h"
#include "stem/route/solver.h"
#include "stem/semantics/priority_table.h"

namespace stem::planner {

/// One RGB-D + segmentation frame. Images are borrowed for the call only.
struct SensorFrame {
  double t_s = 0.0;  ///< time of the frame [s]
  const DepthImage* depth = nullptr;
  const LabelImage* labels = nullptr;       ///< segmentation values (label index + 1, 0 background)
  Transform T_W_C = Transform::Identity();  ///< camera (optical frame) pose
  Pose body;                                ///< body pose at the frame time
  Vec3 velocity_W = Vec3::Zero();           ///< body velocity [m/s]
};

/// What processFrame did with a frame (issue 14: bad input is skipped with a reason, never
/// integrated into the maps and never a crash).
enum class FrameStatus {
  kIntegrated,  ///< depth and labels integrated (non-finite depth pixels are skipped)
  kDepthOnly,   ///< no usable label image: depth integrated, semantics and detection skipped
  kRejected,    ///< nothing integrated, no replanning: the current trajectory goes on
};
const char* toString(FrameStatus status);

struct FrameResult {
  FrameStatus status = FrameStatus::kIntegrated;
  std::string message;  ///< why the frame was (partly) skipped; empty when integrated
  bool integrated() const { return status != FrameStatus::kRejected; }
};

enum class SearchStatus {
  kSearching,  ///< still exploring (the target may already be found)
  /// no visible frontier for LoopConfig::no_frontier_iterations iterations, or no plan for
  /// LoopConfig::max_unplanned_iterations
  kExplorationComplete,
  kTargetFoundStop,  ///< target found and LoopConfig::stop_on_target
};
const char* toString(SearchStatus status);

/// Wall-clock time of the stages of one frame / planning iteration [ms].
struct StageTimings {
  double map_ms = 0;        ///< occupancy integration
  double semantics_ms = 0;  ///< priority mask, 4D cloud, filters, priority grid
  double frontier_ms = 0;   ///< frontier update (planning iterations only, as FUEL)
  double gain_ms = 0;       ///< diffusion + viewpoint gains
  double route_ms = 0;      ///< travel-time matrix + route solver
  double motion_ms = 0;     ///< A*, shortening, trajectory, collision re-check
  double total_ms() const {
    return map_ms + semantics_ms + frontier_ms + gain_ms + route_ms + motion_ms;
  }
  double planning_ms() const { return frontier_ms + gain_ms + route_ms + motion_ms; }
};

/// Why a planning iteration ran (the replanning triggers, fuel_spec.md 5.7).
enum class ReplanTrigger {
  kStart,      ///< no trajectory yet
  kRemaining,  ///< less than LoopConfig::replan_remaining_s of the trajectory left
  kPeriodic,   ///< the trajectory is older than LoopConfig::replan_period_s
  kGoal,       ///< the goal's cluster vanished or changed
  kCollision,  ///< the trajectory ahead meets the inflated map
};
/// "start", "remaining", "periodic", "goal", "collision" (as in records and outputs).
const char* toString(ReplanTrigger trigger);

/// What a planning iteration did.
enum class PlanOutcome {
  kPlanned,  ///< a trajectory towards a node was adopted
  kObserve,  ///< no node: turn in place to observe
  /// exploration complete: no node for LoopConfig::no_frontier_iterations iterations, or no plan
  /// for LoopConfig::max_unplanned_iterations
  kNoFrontier,
  kUnreachable,  ///< no node could be reached: turn in place to observe
};
/// "planned", "observe", "no-frontier", "unreachable" (as in records and outputs).
const char* toString(PlanOutcome outcome);

/// Record of one planning iteration.
struct PlanningRecord {
  double t_s = 0.0;
  ReplanTrigger trigger = ReplanTrigger::kStart;  ///< why the iteration ran
  StageTimings timings;  ///< includes the map/frontier time of the frame that triggered it
  int clusters = 0;      ///< frontier clusters (active + dormant)
  int nodes = 0;         ///< planner nodes after I_min
  PlanOutcome outcome = PlanOutcome::kObserve;
  frontier::ClusterId goal_cluster = frontier::kNoCluster;
  /// Objective the tour was solved with (route::toString); empty when no tour was solved.
  std::string route_objective;
  double route_end_weight = 0.0;  ///< RouteProblem::end_weight of that tour
  /// Nodes of that tour's warm start (RouteStageConfig::warm_start): viewpoints of the previous
  /// tour still present; 0 = cold start.
  int route_warm_nodes = 0;
  /// Unknown-space rule the executed path met (motion::toString: "clear" keeps the vehicle radius
  /// from unknown space, "clear-after-entry" relaxes only the braking distance from the current
  /// velocity, "blocked" only avoids it); empty unless planned.
  std::string path_rule;
  int goal_attempts = 0;           ///< tour goals whose executable path was searched
  int expanded_goal_attempts = 0;  ///< of those, the ones whose searches expanded a node
  /// Executable-path A* expansions of those attempts, the onward legs of fly-throughs before the
  /// last one included (what PathSearchConfig::plan_max_expansions bounds).
  std::int64_t path_expansions = 0;
  /// No plan was adopted and the goals lay beyond a path search's budget (a failed search ran out
  /// of it, or every node left was such a goal's): the iteration does not count towards
  /// LoopConfig::max_unplanned_iterations.
  bool out_of_budget = false;
};

class SearchPlanner {
 public:
  /// Validates everything; throws stem::Error on a bad config, invalid boxes, or camera
  /// intrinsics. `T_B_C` mounts the camera on the body. `priority_table` maps labels to r(label).
  SearchPlanner(const PlannerConfig& config, const AlignedBox& map_bounds,
                const AlignedBox& exploration_box, const CameraIntrinsics& camera,
                const Transform& T_B_C, semantics::PriorityTable priority_table,
                std::uint64_t seed);
  ~SearchPlanner();

  /// Integrates one frame and replans when a trigger fires. Bad input is skipped, never thrown:
  ///  * no depth image, an empty one or one of another size than the camera, a non-finite time,
  ///    pose or velocity, a frame not newer than the last accepted one (out of order), a pose jump
  ///    (LoopConfig::max_pose_jump_m): rejected, nothing is integrated;
  ///  * no label image, an empty one or one of another size than the depth: depth only;
  ///  * NaN / -inf / negative depth pixels are skipped by the map
  ///    (map::OccupancyGrid::integrateDepth).
  /// The result says which, with a message naming the problem.
  FrameResult processFrame(const SensorFrame& frame);
  /// Frames rejected / integrated as depth only so far.
  int rejectedFrames() const { return rejected_frames_; }
  int depthOnlyFrames() const { return depth_only_frames_; }

  /// The trajectory to follow (absolute times). Empty before the first plan: hold position.
  const motion::Trajectory& trajectory() const { return trajectory_; }
  SearchStatus status() const { return status_; }
  bool targetFound() const { return target_found_time_.has_value(); }
  std::optional<double> targetFoundTime() const { return target_found_time_; }
  /// Largest target pixel fraction seen so far.
  double maxTargetFraction() const { return max_target_fraction_; }
  /// True when the planner will not move any more (exploration complete or stopped on target).
  bool finished() const { return status_ != SearchStatus::kSearching; }

  const std::vector<PlanningRecord>& planningRecords() const { return records_; }
  /// Timings of every frame (map + semantics + frontier; planning stages when it planned).
  const std::vector<StageTimings>& frameTimings() const { return frame_timings_; }
  /// The current tour (planner nodes in visiting order) of the last successful plan.
  const std::vector<gain::PlannerNode>& tour() const { return tour_; }

  const PlannerConfig& config() const { return config_; }
  /// Bytes held by the planner's per-voxel arrays (occupancy, priorities, frontier owners,
  /// diffusion): they grow with the voxels written, not with the map's bounding box.
  std::size_t voxelMemoryBytes() const;
  const map::OccupancyGrid& occupancy() const { return *occupancy_; }
  const map::PriorityGrid& priorities() const { return *priority_grid_; }
  /// Frontier clusters as of the last planning iteration (map changes since then are pending).
  const frontier::FrontierMap& frontiers() const { return *frontiers_; }
  const gain::SemanticGain& gain() const { return *gain_; }
  const semantics::PriorityTable& priorityTable() const { return table_; }
  /// Semantic objects found so far (SearchConfig::object_viewpoints); nullptr when that is off.
  const gain::ObjectFinder* objectFinder() const { return objects_.get(); }
  /// Target sightings so far (SearchConfig::target_sightings); nullptr when that is off.
  const gain::TargetSightings* targetSightings() const { return sightings_.get(); }

 private:
  /// Priority mask, 4D cloud, priority grid, objects and target detection of a frame whose label
  /// image is usable; `update` is the frame's occupancy update box. Returns the priority grid's
  /// changed box.
  IndexBox integrateSemantics(const SensorFrame& frame, const IndexBox& update);
  /// The trigger that fires at t_s, if any (checked in the order of ReplanTrigger).
  std::optional<ReplanTrigger> shouldReplan(double t_s) const;
  /// Target sightings' nodes of one iteration: nodes[first + k] looks at sighting sighting[k]; a
  /// sighting without an admissible or reachable viewpoint lends its belief to the node nearest
  /// to it within TargetSightingConfig::approach_radius_m instead (lent[i] sightings to nodes[i],
  /// i < first).
  struct SightingNodes {
    std::size_t first = 0;
    std::vector<int> sighting;
    std::vector<int> lent;
  };
  /// Appends the viewpoints of the open sightings to `nodes` (none once the target is found).
  SightingNodes addSightingNodes(double t_s, const Vec3& from_W,
                                 std::vector<gain::PlannerNode>& nodes);
  /// Adds the sightings' belief to the route weights (and the nodes' gains).
  void weighSightings(const SightingNodes& sighting_nodes, route::RouteProblem& problem,
                      std::vector<gain::PlannerNode>& nodes) const;
  /// Object mode: planner nodes for the current object viewpoints (empty when there are none).
  std::vector<gain::PlannerNode> objectNodes();
  /// Local refinement: the refined goal for the first node of `order` (FUEL 5.4).
  gain::PlannerNode refinedGoal(const std::vector<gain::PlannerNode>& nodes,
                                const std::vector<int>& order, const motion::MotionStart& start);
  /// Gives the pending map changes to the frontier map (start of a planning iteration).
  void updateFrontiers(StageTimings& timings);
  /// One planning iteration (FUEL's planning step): frontiers, route nodes, route, motion.
  void plan(double t_s, const Pose& body, const Vec3& velocity_W, ReplanTrigger trigger,
            StageTimings& timings);
  /// The nodes a route is planned over, in route order 1..n (0 is the start).
  struct RouteNodes {
    std::vector<gain::PlannerNode> nodes;  ///< search nodes, then the sighting nodes
    bool object_mode = false;              ///< the nodes are object viewpoints
    SightingNodes sightings;               ///< where the sighting nodes begin, and whose they are
    /// A node was left out because its cluster's last path search ran out of budget (it may be
    /// reachable): such an iteration never counts towards exploration complete.
    bool hides_out_of_budget = false;
  };
  /// The route nodes from `start`: frontier viewpoints with gains (without clusters marked
  /// unreachable), or the object viewpoints in object mode, then the sightings' viewpoints.
  RouteNodes routeNodes(double t_s, const motion::MotionStart& start);
  /// The travel-time matrix, the route weights and the tour over {start} + nodes.
  route::RouteResult solveRoute(RouteNodes& route_nodes, const motion::MotionStart& start,
                                bool coverage, PlanningRecord& record);
  /// What followTour did.
  enum class TourOutcome {
    kPlanned,      ///< a motion towards a node was commanded
    kUnreachable,  ///< no node tried could be reached (their reachable space was exhausted)
    kOutOfBudget,  ///< none could be reached, and a path search ran out of its budget
  };
  /// Commands the motion to the first reachable node of `order` (at most 4 tried, within
  /// PathSearchConfig::plan_max_expansions; unreachable ones are marked).
  TourOutcome followTour(double t_s, const motion::MotionStart& start,
                         const RouteNodes& route_nodes, const std::vector<int>& order,
                         PlanningRecord& record);
  /// Turns in place to observe the surroundings and records `outcome`.
  /// True when LoopConfig::max_unplanned_iterations iterations in a row, over at least
  /// LoopConfig::unreachable_retry_s (so every unreachable cluster was retried), adopted no plan.
  bool outOfReach(double t_s) const {
    return iterations_without_plan_ >= config_.loop.max_unplanned_iterations &&
           t_s - first_unplanned_s_ >= config_.loop.unreachable_retry_s;
  }
  /// Counts an iteration that adopted no plan (from t_s).
  void countUnplanned(double t_s) {
    if (iterations_without_plan_++ == 0) first_unplanned_s_ = t_s;
  }
  /// Ends the search as exploration complete: holds position, records kNoFrontier.
  void completeExploration(const motion::MotionStart& start, PlanningRecord& record);
  void observe(const motion::MotionStart& start, PlanOutcome outcome, StageTimings& timings,
               PlanningRecord& record);
  bool trajectoryCollides(double t_s) const;
  bool segmentFree(const Vec3& a_W, const Vec3& b_W) const;
  /// The motion from `start` along `legs` whose paths met `path_rule`: corner blends under the
  /// same rule; for kClear, when the entry from the current velocity cannot keep it, the rule is
  /// relaxed within the braking distance of the start only, and only then the whole motion only
  /// avoids unknown space. `rule_used` names the rule the motion met (PlanningRecord::path_rule).
  motion::Trajectory motionAlong(const motion::MotionStart& start,
                                 const std::vector<motion::MotionLeg>& legs,
                                 motion::UnknownPolicy path_rule, std::string& rule_used) const;
  /// Commands `next` (from motion::continueWith / motion::hold) from `start_t_s` on; std::nullopt
  /// keeps the current trajectory. Returns whether a new one was commanded.
  bool command(std::optional<motion::Trajectory> next, double start_t_s);
  /// Holds position from `start` (motion::hold).
  void holdPosition(const motion::MotionStart& start);

  PlannerConfig config_;
  CameraIntrinsics camera_;
  Transform T_B_C_;
  semantics::PriorityTable table_;
  std::uint64_t seed_;
  std::unique_ptr<map::OccupancyGrid> occupancy_;
  std::unique_ptr<map::PriorityGrid> priority_grid_;
  std::unique_ptr<frontier::FrontierMap> frontiers_;
  std::unique_ptr<gain::SemanticGain> gain_;
  std::unique_ptr<route::RouteSolver> solver_;
  /// Coverage route once the target is found (SearchConfig::coverage_after_target), else null.
  std::unique_ptr<route::RouteSolver> coverage_solver_;
  std::unique_ptr<TravelTimeMatrix> travel_;
  std::unique_ptr<motion::GridAStar> astar_;
  /// The executable searches' fallback lattice (path.coarse_fallback_lattice_step); null when off.
  std::unique_ptr<motion::GridAStar> coarse_astar_;
  /// SearchConfig::object_viewpoints (else null): objects and their viewpoints.
  std::unique_ptr<gain::ObjectFinder> objects_;
  std::unique_ptr<gain::ObjectViewpointPlanner> object_viewpoints_;
  IndexBox object_bound_;  ///< local bounds of the frames since the last planning iteration
  /// SearchConfig::target_sightings (else null).
  std::unique_ptr<gain::TargetSightings> sightings_;
  std::int64_t next_object_node_id_ = std::int64_t{1} << 48;  ///< travel ids of object nodes

  motion::Trajectory trajectory_;
  double trajectory_start_s_ = 0.0;  ///< when the current plan took over
  frontier::ClusterId goal_cluster_ = frontier::kNoCluster;
  std::vector<gain::PlannerNode> tour_;
  /// Viewpoint ids of the last solved search tour in order (RouteStageConfig::warm_start only).
  std::vector<std::int64_t> previous_tour_viewpoints_;
  /// A cluster whose viewpoint could not be reached.
  struct UnreachableMark {
    double t_s = 0.0;            ///< time of the failure [s]
    bool out_of_budget = false;  ///< the path search ran out of its budget
  };
  /// Clusters whose viewpoint could not be reached; retried after
  /// LoopConfig::unreachable_retry_s.
  std::unordered_map<frontier::ClusterId, UnreachableMark> unreachable_;
  IndexBox pending_update_;  ///< map changes not yet given to the frontier map
  int iterations_without_nodes_ = 0;
  int iterations_without_plan_ = 0;  ///< consecutive iterations that adopted no plan
  double first_unplanned_s_ = 0.0;   ///< time of the first of them [s]
  int planning_iteration_ = 0;
  SearchStatus status_ = SearchStatus::kSearching;
  std::optional<double> target_found_time_;
  double max_target_fraction_ = 0.0;
  std::vector<PlanningRecord> records_;
  std::vector<StageTimings> frame_timings_;
  std::optional<double> last_accepted_t_;  ///< time of the last integrated frame
  std::optional<Pose> last_pose_;          ///< body pose of the previous well-formed frame
  double last_pose_t_ = 0.0;
  int rejected_frames_ = 0;
  int depth_only_frames_ = 0;
  PriorityMask mask_;  ///< scratch
  map::PriorityCloud near_cloud_,
      far_cloud_;  ///< scratch: semantic points within / beyond map range
};

}  // namespace stem::planner
