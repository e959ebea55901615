#include "stem/planner/search_planner.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <span>
#include <sstream>
#include <unordered_map>

#include "stem/core/error.h"
#include "stem/core/timer.h"
#include "stem/gain/expected_time.h"
#include "stem/motion/continuation.h"
#include "stem/motion/fly_through.h"
#include "stem/perception/priority_cloud.h"
#include "stem/planner/path_planning.h"
#include "stem/route/problem.h"

namespace stem::planner {

const char* toString(FrameStatus status) {
  switch (status) {
    case FrameStatus::kIntegrated:
      return "integrated";
    case FrameStatus::kDepthOnly:
      return "depth-only";
    case FrameStatus::kRejected:
      return "rejected";
  }
  return "?";
}

const char* toString(SearchStatus status) {
  switch (status) {
    case SearchStatus::kSearching:
      return "searching";
    case SearchStatus::kExplorationComplete:
      return "exploration-complete";
    case SearchStatus::kTargetFoundStop:
      return "target-found-stop";
  }
  return "?";
}

const char* toString(ReplanTrigger trigger) {
  switch (trigger) {
    case ReplanTrigger::kStart:
      return "start";
    case ReplanTrigger::kRemaining:
      return "remaining";
    case ReplanTrigger::kPeriodic:
      return "periodic";
    case ReplanTrigger::kGoal:
      return "goal";
    case ReplanTrigger::kCollision:
      return "collision";
  }
  return "?";
}

const char* toString(PlanOutcome outcome) {
  switch (outcome) {
    case PlanOutcome::kPlanned:
      return "planned";
    case PlanOutcome::kObserve:
      return "observe";
    case PlanOutcome::kNoFrontier:
      return "no-frontier";
    case PlanOutcome::kUnreachable:
      return "unreachable";
  }
  return "?";
}

SearchPlanner::SearchPlanner(const PlannerConfig& config, const AlignedBox& map_bounds,
                             const AlignedBox& exploration_box, const CameraIntrinsics& camera,
                             const Transform& T_B_C, semantics::PriorityTable priority_table,
                             std::uint64_t seed)
    : config_(config),
      camera_(camera),
      T_B_C_(T_B_C),
      table_(std::move(priority_table)),
      seed_(seed) {
  config_.validate();
  camera_.validate();
  if (!T_B_C_.matrix().allFinite()) fail("SearchPlanner: camera mount T_B_C is not finite");
  if (table_.pMax() != static_cast<int>(config_.priority.p_max)) {
    fail("SearchPlanner: the priority table's p_max (", table_.pMax(),
         ") differs from priority.p_max (", config_.priority.p_max, ")");
  }
  // One sensor: the coverage model uses the real camera with the map's ray length.
  config_.frontier.camera = camera_;
  config_.frontier.camera.max_range_m = config_.map.max_ray_length_m;
  // The unknown-clearance counts serve only the clear path search: not kept when it is off.
  config_.map.track_unknown_clearance = config_.path.clear_of_unknown;
  occupancy_ = std::make_unique<map::OccupancyGrid>(config_.map, map_bounds, exploration_box);
  priority_grid_ = std::make_unique<map::PriorityGrid>(config_.priority, occupancy_->geometry());
  frontiers_ = std::make_unique<frontier::FrontierMap>(config_.frontier, *occupancy_);
  gain_ = std::make_unique<gain::SemanticGain>(config_.gain, occupancy_->geometry());
  solver_ = route::makeRouteSolver(config_.route.solver, config_.route.solvers);
  if (config_.search.coverage_after_target) {
    coverage_solver_ = route::makeRouteSolver(route::SolverType::kTsp, config_.route.solvers);
  }
  TravelTimeConfig travel;
  travel.limits = config_.motion.limits;
  travel.astar.unknown = config_.path.optimistic_costs ? motion::UnknownPolicy::kOptimistic
                                                       : motion::UnknownPolicy::kBlocked;
  travel.astar.max_expansions = config_.path.travel_time_max_expansions;
  travel.astar.lattice_step = config_.path.travel_time_lattice_step;
  travel.update_max_expansions = config_.path.travel_time_update_expansions;
  travel.astar.goal_pocket_expansions = config_.path.pocket_check_expansions;
  travel.retry_unreachable_after_m = config_.path.travel_time_retry_after_m;
  travel_ = std::make_unique<TravelTimeMatrix>(travel);
  motion::AStarConfig astar;
  astar.unknown = motion::UnknownPolicy::kBlocked;
  astar.max_expansions = config_.path.max_expansions;
  astar.goal_pocket_expansions = config_.path.pocket_check_expansions;
  astar_ = std::make_unique<motion::GridAStar>(astar);
  if (config_.path.coarse_fallback_lattice_step > 0) {
    astar.lattice_step = config_.path.coarse_fallback_lattice_step;
    coarse_astar_ = std::make_unique<motion::GridAStar>(astar);
  }
  if (config_.search.object_viewpoints) {
    objects_ = std::make_unique<gain::ObjectFinder>();
    object_viewpoints_ = std::make_unique<gain::ObjectViewpointPlanner>(
        gain::ObjectViewpointConfig{}, camera_, T_B_C_);
  }
  if (config_.search.target_sightings) {
    sightings_ = std::make_unique<gain::TargetSightings>(config_.search.sighting, camera_, T_B_C_);
  }
}

SearchPlanner::~SearchPlanner() = default;

namespace {

/// The reason a frame cannot be integrated at all ("" = it can).
std::string frameProblem(const SensorFrame& frame, const CameraIntrinsics& camera) {
  std::ostringstream out;
  if (frame.depth == nullptr || frame.depth->empty()) {
    out << "no depth image";
  } else if (!frame.depth->sameShape(camera.width, camera.height)) {
    out << "depth image is " << frame.depth->width() << " x " << frame.depth->height()
        << " but the camera is " << camera.width << " x " << camera.height;
  } else if (!std::isfinite(frame.t_s) || !frame.T_W_C.matrix().allFinite() ||
             !frame.body.isFinite() || !frame.velocity_W.allFinite()) {
    out << "non-finite time, pose or velocity";
  }
  return out.str();
}

/// The reason the label image cannot be used ("" = it can).
std::string labelProblem(const SensorFrame& frame) {
  if (frame.labels == nullptr || frame.labels->empty()) return "no label image";
  if (!frame.depth->sameShape(*frame.labels)) {
    std::ostringstream out;
    out << "label image is " << frame.labels->width() << " x " << frame.labels->height()
        << " but the depth image is " << frame.depth->width() << " x " << frame.depth->height();
    return out.str();
  }
  return "";
}

double targetFraction(const LabelImage& labels, SegmentationValue target) {
  if (target == kBackground) return 0.0;
  std::size_t count = 0;
  for (const auto value : labels.pixels()) count += value == target;
  return static_cast<double>(count) / static_cast<double>(labels.size());
}

}  // namespace

FrameResult SearchPlanner::processFrame(const SensorFrame& frame) {
  FrameResult result;
  const auto reject = [&](const std::string& why) {
    ++rejected_frames_;
    result.status = FrameStatus::kRejected;
    std::ostringstream out;
    out << "frame at t = " << frame.t_s << " s rejected: " << why;
    result.message = out.str();
    return result;
  };
  if (const std::string problem = frameProblem(frame, camera_); !problem.empty()) {
    return reject(problem);
  }
  if (last_accepted_t_ && !(frame.t_s > *last_accepted_t_)) {
    std::ostringstream out;
    out << "out of order (not newer than the last integrated frame at t = " << *last_accepted_t_
        << " s)";
    return reject(out.str());
  }
  if (last_pose_) {
    // Plausible motion since the previous frame: the limits plus a margin for estimate noise.
    const double dt = std::max(0.0, frame.t_s - last_pose_t_);
    const double moved = (frame.body.position_W - last_pose_->position_W).norm();
    const double turned = std::abs(wrapAngle(frame.body.yaw_rad - last_pose_->yaw_rad));
    const double max_moved =
        config_.loop.max_pose_jump_m + 2.0 * config_.motion.limits.max_speed_m_s * dt;
    const double max_turned =
        config_.loop.max_yaw_jump_rad + 2.0 * config_.motion.limits.max_yaw_rate_rad_s * dt;
    last_pose_ = frame.body;  // a lasting relocalisation is accepted with the next frame
    last_pose_t_ = frame.t_s;
    if (moved > max_moved || turned > max_turned) {
      std::ostringstream out;
      out << "pose jump of " << moved << " m / " << turned << " rad in " << dt
          << " s (accepted: " << max_moved << " m / " << max_turned << " rad)";
      return reject(out.str());
    }
  } else {
    last_pose_ = frame.body;
    last_pose_t_ = frame.t_s;
  }
  last_accepted_t_ = frame.t_s;
  const std::string label_problem = labelProblem(frame);
  const bool use_labels = label_problem.empty();
  if (!use_labels) {
    ++depth_only_frames_;
    result.status = FrameStatus::kDepthOnly;
    std::ostringstream out;
    out << "frame at t = " << frame.t_s << " s: " << label_problem
        << "; depth integrated, semantics skipped";
    result.message = out.str();
  }

  StageTimings timings;
  Stopwatch watch;
  const IndexBox update = occupancy_->integrateDepth(*frame.depth, camera_, frame.T_W_C);
  timings.map_ms = watch.elapsedMs();

  watch.restart();
  const IndexBox semantic_update = use_labels ? integrateSemantics(frame, update) : IndexBox{};
  gain_->updateClues(*priority_grid_, *occupancy_, semantic_update.merged(update));
  timings.semantics_ms = watch.elapsedMs();

  // The frontier structure is updated at the start of each planning iteration, as FUEL's
  // searchFrontiers (fuel_spec.md 2.3); between iterations the map changes accumulate here.
  pending_update_ = pending_update_.merged(update);

  if (status_ == SearchStatus::kSearching && config_.loop.stop_on_target && target_found_time_) {
    status_ = SearchStatus::kTargetFoundStop;
    holdPosition(
        motion::MotionStart{frame.t_s, frame.body.position_W, Vec3::Zero(), frame.body.yaw_rad});
  }
  if (status_ == SearchStatus::kSearching) {
    if (const std::optional<ReplanTrigger> trigger = shouldReplan(frame.t_s)) {
      plan(frame.t_s, frame.body, frame.velocity_W, *trigger, timings);
    }
  }
  frame_timings_.push_back(timings);
  return result;
}

IndexBox SearchPlanner::integrateSemantics(const SensorFrame& frame, const IndexBox& update) {
  table_.mask(*frame.labels, mask_);
  perception::BackProjectionConfig projection =
      perception::BackProjectionConfig::fromOccupancy(config_.map);
  const double map_range_m = projection.max_ray_length_m;
  projection.max_ray_length_m = std::max(map_range_m, config_.search.semantic_range_m);
  const map::PriorityCloud cloud = perception::filterPriorityCloud(
      perception::backProjectPriorityMask(*frame.depth, mask_, camera_, frame.T_W_C, projection),
      config_.perception);
  IndexBox semantic_update;
  if (projection.max_ray_length_m > map_range_m) {
    // Points beyond the occupancy range carry their priority into voxels the occupancy map has
    // not integrated, so the occupied-voxel rule cannot apply to them.
    near_cloud_.clear();
    far_cloud_.clear();
    const Vec3 camera_W = frame.T_W_C.translation();
    for (const map::PriorityPoint& point : cloud) {
      ((point.p_W - camera_W).norm() <= map_range_m ? near_cloud_ : far_cloud_).push_back(point);
    }
    semantic_update = priority_grid_->integrate(near_cloud_, *occupancy_);
    semantic_update = semantic_update.merged(
        priority_grid_->integrate(far_cloud_, *occupancy_, map::OccupancyRule::kIgnore));
  } else {
    semantic_update = priority_grid_->integrate(cloud, *occupancy_);
  }
  if (objects_ && !update.empty()) {
    // The original's local bound: the frame's update box + 0.5 m in x and y, the map's full height.
    IndexBox bound = update.inflated(5).intersected(occupancy_->geometry().indexBounds());
    bound.min.z() = 0;
    bound.max.z() = occupancy_->geometry().dims().z();
    objects_->update(*priority_grid_, *occupancy_, bound);
    object_bound_ = object_bound_.merged(bound);
  }
  const double fraction = targetFraction(*frame.labels, table_.targetValue());
  max_target_fraction_ = std::max(max_target_fraction_, fraction);
  if (config_.loop.detect_target && !target_found_time_ &&
      fraction >= config_.loop.target_pixel_fraction) {
    target_found_time_ = frame.t_s;
  }
  if (sightings_ && !target_found_time_) {
    sightings_->observe(*frame.depth, *frame.labels, table_.targetValue(), frame.T_W_C, frame.t_s,
                        *occupancy_);
  }
  return semantic_update;
}

void SearchPlanner::updateFrontiers(StageTimings& timings) {
  Stopwatch watch;
  if (!pending_update_.empty()) {
    frontiers_->update(*occupancy_, pending_update_);
    pending_update_ = IndexBox{};
  }
  timings.frontier_ms = watch.elapsedMs();
}

std::size_t SearchPlanner::voxelMemoryBytes() const {
  return occupancy_->voxelMemoryBytes() + priority_grid_->voxelMemoryBytes() +
         frontiers_->voxelMemoryBytes() + gain_->diffusion().voxelMemoryBytes();
}

std::optional<ReplanTrigger> SearchPlanner::shouldReplan(double t_s) const {
  const LoopConfig& loop = config_.loop;
  if (trajectory_.empty()) return ReplanTrigger::kStart;
  const double age = t_s - trajectory_start_s_;
  if (trajectory_.endTime() - t_s < loop.replan_remaining_s) return ReplanTrigger::kRemaining;
  if (age > loop.replan_period_s) return ReplanTrigger::kPeriodic;
  if (goal_cluster_ != frontier::kNoCluster && age > loop.goal_change_min_age_s &&
      frontiers_->isInvalidated(*occupancy_, goal_cluster_, pending_update_)) {
    return ReplanTrigger::kGoal;
  }
  if (trajectoryCollides(t_s)) return ReplanTrigger::kCollision;
  return std::nullopt;
}

void SearchPlanner::plan(double t_s, const Pose& body, const Vec3& velocity_W,
                         ReplanTrigger trigger, StageTimings& timings) {
  ++planning_iteration_;
  PlanningRecord record;
  record.t_s = t_s;
  record.trigger = trigger;
  updateFrontiers(timings);

  // Start state: the current trajectory a short horizon ahead, or the vehicle itself.
  const motion::MotionStart start =
      motion::continuationStart(trajectory_, t_s, config_.loop.start_horizon_s,
                                {t_s, body.position_W, velocity_W, body.yaw_rad});

  Stopwatch watch;
  // Coverage after the target: its belief is resolved, the gains become coverage counts and the
  // route the shortest path.
  const bool coverage = coverage_solver_ && target_found_time_.has_value();
  if (coverage) gain_->resolveTarget();
  RouteNodes route_nodes = routeNodes(t_s, start);
  timings.gain_ms = watch.elapsedMs();
  record.clusters = static_cast<int>(frontiers_->clusters().size());
  record.nodes = static_cast<int>(route_nodes.nodes.size());

  if (route_nodes.nodes.empty() && route_nodes.hides_out_of_budget) {
    // Nodes remain but lie beyond a path search's budget: not complete, retried later.
    record.out_of_budget = true;
    observe(start, PlanOutcome::kUnreachable, timings, record);
    record.timings = timings;
    records_.push_back(record);
    return;
  }
  if (route_nodes.nodes.empty()) {
    ++iterations_without_nodes_;
    countUnplanned(t_s);
    if (iterations_without_nodes_ >= config_.loop.no_frontier_iterations || outOfReach(t_s)) {
      completeExploration(start, record);
    } else {
      observe(start, PlanOutcome::kObserve, timings, record);
    }
    record.timings = timings;
    records_.push_back(record);
    return;
  }
  iterations_without_nodes_ = 0;

  watch.restart();
  const route::RouteResult result = solveRoute(route_nodes, start, coverage, record);
  timings.route_ms = watch.elapsedMs();

  watch.restart();
  const TourOutcome tour = followTour(t_s, start, route_nodes, result.order, record);
  if (tour == TourOutcome::kPlanned) {
    timings.motion_ms = watch.elapsedMs();
    iterations_without_plan_ = 0;
  } else {
    record.path_rule.clear();  // no plan adopted
    // Only searches that exhausted the reachable space count towards "out of reach".
    record.out_of_budget = tour == TourOutcome::kOutOfBudget;
    if (!record.out_of_budget) countUnplanned(t_s);
    if (outOfReach(t_s)) {
      completeExploration(start, record);
    } else {
      observe(start, PlanOutcome::kUnreachable, timings, record);
    }
  }
  record.timings = timings;
  records_.push_back(record);
}

SearchPlanner::RouteNodes SearchPlanner::routeNodes(double t_s, const motion::MotionStart& start) {
  // Forget unreachable marks of clusters that no longer exist or whose retry time has come.
  std::erase_if(unreachable_, [&](const auto& mark) {
    return frontiers_->find(mark.first) == nullptr ||
           t_s - mark.second.t_s >= config_.loop.unreachable_retry_s;
  });
  RouteNodes out;
  // Whether a node is kept, noting the ones left out for a search that ran out of budget.
  const auto keep = [&](const gain::PlannerNode& node) {
    const auto mark = unreachable_.find(node.cluster);
    if (mark == unreachable_.end()) return true;
    out.hides_out_of_budget = out.hides_out_of_budget || mark->second.out_of_budget;
    return false;
  };
  std::vector<gain::PlannerNode>& nodes = out.nodes;
  for (const auto& node :
       gain_->update(*priority_grid_, *occupancy_, *frontiers_, start.position_W)) {
    if (keep(node)) nodes.push_back(node);
  }
  if (objects_) {
    // Object mode replaces the frontier nodes while any object viewpoint exists; it never counts
    // towards exploration complete (stem_original.md 3.6).
    std::vector<gain::PlannerNode> object_nodes = objectNodes();
    if (!object_nodes.empty()) {
      nodes = std::move(object_nodes);
      out.object_mode = true;
    }
  }
  if (nodes.empty() && config_.search.fallback_to_any_gain && !target_found_time_) {
    // Search-aware termination: while the target is missing, every remaining frontier is worth
    // a visit before giving up.
    for (const auto& node : gain_->nodesWithoutMinGain(*frontiers_)) {
      if (keep(node)) nodes.push_back(node);
    }
  }
  out.sightings = addSightingNodes(t_s, start.position_W, nodes);
  return out;
}

route::RouteResult SearchPlanner::solveRoute(RouteNodes& route_nodes,
                                             const motion::MotionStart& start, bool coverage,
                                             PlanningRecord& record) {
  std::vector<gain::PlannerNode>& nodes = route_nodes.nodes;
  route::RouteProblem problem;
  problem.objective = coverage ? route::Objective::kTspOpen : config_.route.objective;
  std::vector<TravelNode> travel_nodes;
  travel_nodes.reserve(nodes.size());
  for (const auto& node : nodes)
    travel_nodes.push_back({node.viewpoint, node.position_W, node.yaw_rad});
  travel_->update(*occupancy_, Pose{start.position_W, start.yaw_rad}, travel_nodes,
                  start.velocity_W);
  problem.costs = travel_->costs();
  problem.weights.assign(nodes.size() + 1, 0.0);
  const std::span<const gain::PlannerNode> search_nodes(nodes.data(), route_nodes.sightings.first);
  if (config_.search.expected_time && !coverage && !route_nodes.object_mode) {
    const gain::ExpectedTimeWeights belief = gain::expectedTimeWeights(
        *occupancy_, frontiers_->config().camera, search_nodes, gain_->clueMass());
    std::copy(belief.weights.begin(), belief.weights.end(), problem.weights.begin() + 1);
    problem.end_weight = belief.end_weight;
  } else {
    for (std::size_t i = 0; i < search_nodes.size(); ++i) problem.weights[i + 1] = nodes[i].gain;
  }
  weighSightings(route_nodes.sightings, problem, nodes);
  const bool warm = config_.route.warm_start && !coverage;
  if (warm) {
    // The previous tour's viewpoints still present, in their order (ids are unique per node).
    std::unordered_map<std::int64_t, int> current;
    for (std::size_t k = 0; k < nodes.size(); ++k)
      current.emplace(nodes[k].viewpoint, static_cast<int>(k) + 1);
    std::vector<int> current_of(previous_tour_viewpoints_.size() + 1, -1);
    current_of[0] = 0;
    std::vector<int> previous_order(current_of.size());
    std::iota(previous_order.begin(), previous_order.end(), 0);
    std::vector<char> used(nodes.size() + 1, 0);
    for (std::size_t k = 0; k < previous_tour_viewpoints_.size(); ++k) {
      const auto it = current.find(previous_tour_viewpoints_[k]);
      if (it == current.end() || used[static_cast<std::size_t>(it->second)] != 0) continue;
      used[static_cast<std::size_t>(it->second)] = 1;
      current_of[k + 1] = it->second;
    }
    problem.initial_order = route::warmStartOrder(previous_order, current_of);
    record.route_warm_nodes = static_cast<int>(problem.initial_order.size()) - 1;
  }
  route::RouteResult result =
      (coverage ? *coverage_solver_ : *solver_)
          .solve(problem, config_.route.stop,
                 seed_ * 1000003ULL + static_cast<std::uint64_t>(planning_iteration_));
  record.route_objective = std::string(route::toString(problem.objective));
  record.route_end_weight = problem.end_weight;
  if (warm) {
    previous_tour_viewpoints_.clear();
    for (std::size_t k = 1; k < result.order.size(); ++k)
      previous_tour_viewpoints_.push_back(
          nodes[static_cast<std::size_t>(result.order[k] - 1)].viewpoint);
  }
  return result;
}

SearchPlanner::TourOutcome SearchPlanner::followTour(double t_s, const motion::MotionStart& start,
                                                     const RouteNodes& route_nodes,
                                                     const std::vector<int>& order,
                                                     PlanningRecord& record) {
  const std::vector<gain::PlannerNode>& nodes = route_nodes.nodes;
  const std::size_t first_sighting_node = route_nodes.sightings.first;
  const auto node_at = [&](std::size_t k) -> const gain::PlannerNode& {
    return nodes[static_cast<std::size_t>(order[k] - 1)];
  };
  constexpr int kMaxGoalAttempts = 4;
  int attempts = 0;
  const bool refine =
      config_.search.local_refinement && !route_nodes.object_mode && order.size() > 1;
  const gain::PlannerNode refined = refine ? refinedGoal(nodes, order, start) : gain::PlannerNode{};
  const auto path_expansions = [&] {
    return astar_->totalExpansions() + (coarse_astar_ ? coarse_astar_->totalExpansions() : 0);
  };
  const std::int64_t expansions_before = path_expansions();
  const auto budget_left = [&] {
    return config_.path.plan_max_expansions == 0 ||
           path_expansions() - expansions_before < config_.path.plan_max_expansions;
  };
  bool out_of_budget = false;  // a failed attempt's search ran out of its budget
  // The map does not change while the goals are tried: their searches share what they read.
  const motion::AStarBatch batch(astar_.get());
  const motion::AStarBatch coarse_batch(coarse_astar_.get());
  for (std::size_t k = 1; k < order.size() && attempts < kMaxGoalAttempts && budget_left();
       ++k, ++attempts) {
    const gain::PlannerNode& goal = refine && k == 1 ? refined : node_at(k);
    const std::int64_t attempt_start = path_expansions();
    bool path_out_of_budget = false;
    const std::optional<ExecutablePath> path =
        executablePath(*occupancy_, *astar_, start.position_W, goal.position_W, config_.path,
                       coarse_astar_.get(), &path_out_of_budget);
    record.goal_attempts = attempts + 1;
    if (path_expansions() > attempt_start) ++record.expanded_goal_attempts;
    record.path_expansions = path_expansions() - expansions_before;
    const std::size_t goal_index = static_cast<std::size_t>(order[k] - 1);
    const auto mark_unreachable = [&] {
      out_of_budget = out_of_budget || path_out_of_budget;
      if (goal.cluster != frontier::kNoCluster)
        unreachable_.emplace(goal.cluster, UnreachableMark{t_s, path_out_of_budget});
      if (goal_index >= first_sighting_node) {
        sightings_->postpone(route_nodes.sightings.sighting[goal_index - first_sighting_node],
                             t_s + config_.loop.unreachable_retry_s);
      }
    };
    if (!path) {
      mark_unreachable();
      continue;
    }
    const std::vector<Vec3>& waypoints = path->waypoints_W;
    std::vector<motion::MotionLeg> legs{{waypoints, goal.yaw_rad}};
    // Corner blends keep to the rule the path was found under.
    motion::UnknownPolicy blend_rule = path->unknown;
    if (config_.motion.fly_through && k + 1 < order.size() && !waypoints.empty() &&
        (waypoints.back() - goal.position_W).norm() < 1e-6) {
      // Fly through the goal towards the next node of the tour instead of stopping there; the
      // second leg is optional (the plan simply ends at the goal when it has no path).
      const gain::PlannerNode& after = node_at(k + 1);
      if (auto onward = executablePath(*occupancy_, *astar_, goal.position_W, after.position_W,
                                       config_.path, coarse_astar_.get())) {
        if (onward->unknown != motion::UnknownPolicy::kClear) blend_rule = onward->unknown;
        legs.push_back({std::move(onward->waypoints_W), after.yaw_rad});
      }
    }
    const motion::Trajectory next = motionAlong(start, legs, blend_rule, record.path_rule);
    bool clear = motion::continuesFrom(next, start);
    const auto& samples = next.samples();
    for (std::size_t i = 1; i < samples.size() && clear; ++i) {
      clear = occupancy_->isSegmentClear(samples[i - 1].position_W, samples[i].position_W,
                                         map::RayBlocking::kInflated);
    }
    if (!clear) {
      mark_unreachable();
      continue;
    }
    command(motion::splice(trajectory_, next, start.t_s, config_.loop.start_horizon_s), start.t_s);
    goal_cluster_ = goal.cluster;
    tour_.clear();
    for (std::size_t j = k; j < order.size(); ++j) tour_.push_back(node_at(j));
    record.goal_cluster = goal.cluster;
    record.outcome = PlanOutcome::kPlanned;
    return TourOutcome::kPlanned;
  }
  return out_of_budget ? TourOutcome::kOutOfBudget : TourOutcome::kUnreachable;
}

void SearchPlanner::completeExploration(const motion::MotionStart& start, PlanningRecord& record) {
  status_ = SearchStatus::kExplorationComplete;
  holdPosition(start);
  record.outcome = PlanOutcome::kNoFrontier;
}

void SearchPlanner::observe(const motion::MotionStart& start, PlanOutcome outcome,
                            StageTimings& timings, PlanningRecord& record) {
  // Turn in place to observe the surroundings (from rest at the start position).
  Stopwatch watch;
  const motion::Trajectory turn = motion::planTrajectory(
      start, {}, wrapAngle(start.yaw_rad + config_.loop.observe_turn_rad), config_.motion,
      [this](const Vec3& a, const Vec3& b) { return segmentFree(a, b); });
  // The current trajectory ends at rest: when the new one cannot continue its velocity (its
  // braking prefix is blocked), keep following the current one and decide again later.
  command(motion::continueWith(trajectory_, turn, start, config_.loop.start_horizon_s), start.t_s);
  goal_cluster_ = frontier::kNoCluster;
  tour_.clear();
  timings.motion_ms = watch.elapsedMs();
  record.outcome = outcome;
}

}  // namespace stem::planner
