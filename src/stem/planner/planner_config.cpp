#include "stem/planner/planner_config.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "stem/core/error.h"
#include "stem/core/paths.h"

namespace stem::planner {

void RouteStageConfig::validate() const {
  stop.validate();
  solvers.validate();
}

void PathSearchConfig::validate() const {
  checkField(std::isfinite(max_plan_length_m) && max_plan_length_m > 0.5, "PathSearchConfig",
             "max_plan_length_m", max_plan_length_m, "must be > 0.5 m");
  checkField(max_expansions >= 100, "PathSearchConfig", "max_expansions", max_expansions,
             "must be >= 100");
  checkField(plan_max_expansions >= 0, "PathSearchConfig", "plan_max_expansions",
             plan_max_expansions, "must be >= 0 node expansions (0 = no limit)");
  checkField(travel_time_max_expansions >= 100, "PathSearchConfig", "travel_time_max_expansions",
             travel_time_max_expansions, "must be >= 100");
  checkField(travel_time_lattice_step >= 1 && travel_time_lattice_step <= 8, "PathSearchConfig",
             "travel_time_lattice_step", travel_time_lattice_step, "must be in [1, 8] voxels");
  checkField(coarse_fallback_lattice_step == 0 ||
                 (coarse_fallback_lattice_step >= 2 && coarse_fallback_lattice_step <= 8),
             "PathSearchConfig", "coarse_fallback_lattice_step", coarse_fallback_lattice_step,
             "must be 0 (off) or in [2, 8] voxels");
  checkField(travel_time_update_expansions >= 0, "PathSearchConfig",
             "travel_time_update_expansions", travel_time_update_expansions,
             "must be >= 0 node expansions (0 = no limit)");
  checkField(std::isfinite(travel_time_retry_after_m) && travel_time_retry_after_m >= 0,
             "PathSearchConfig", "travel_time_retry_after_m", travel_time_retry_after_m,
             "must be finite and >= 0 m");
  checkField(pocket_check_expansions >= 0, "PathSearchConfig", "pocket_check_expansions",
             pocket_check_expansions, "must be >= 0 (0 = off)");
}

void LoopConfig::validate() const {
  checkField(target_pixel_fraction > 0 && target_pixel_fraction <= 1, "LoopConfig",
             "target_pixel_fraction", target_pixel_fraction, "must be in (0, 1]");
  checkField(no_frontier_iterations >= 1, "LoopConfig", "no_frontier_iterations",
             no_frontier_iterations, "must be >= 1");
  checkField(max_unplanned_iterations >= 1, "LoopConfig", "max_unplanned_iterations",
             max_unplanned_iterations, "must be >= 1");
  checkField(replan_remaining_s >= 0 && std::isfinite(replan_remaining_s), "LoopConfig",
             "replan_remaining_s", replan_remaining_s, "must be >= 0 s");
  checkField(replan_period_s > 0 && std::isfinite(replan_period_s), "LoopConfig", "replan_period_s",
             replan_period_s, "must be > 0 s");
  checkField(goal_change_min_age_s >= 0 && std::isfinite(goal_change_min_age_s), "LoopConfig",
             "goal_change_min_age_s", goal_change_min_age_s, "must be >= 0 s");
  checkField(start_horizon_s >= 0 && start_horizon_s <= 2.0, "LoopConfig", "start_horizon_s",
             start_horizon_s, "must be in [0, 2] s");
  checkField(collision_check_distance_m >= 0 && std::isfinite(collision_check_distance_m),
             "LoopConfig", "collision_check_distance_m", collision_check_distance_m,
             "must be >= 0 m");
  checkField(observe_turn_rad > 0 && observe_turn_rad <= 2 * kPi, "LoopConfig", "observe_turn_rad",
             observe_turn_rad, "must be in (0, 2 pi]");
  checkField(std::isfinite(unreachable_retry_s) && unreachable_retry_s > 0, "LoopConfig",
             "unreachable_retry_s", unreachable_retry_s, "must be > 0 s");
  checkField(std::isfinite(max_pose_jump_m) && max_pose_jump_m > 0, "LoopConfig", "max_pose_jump_m",
             max_pose_jump_m, "must be finite and > 0 m");
  checkField(std::isfinite(max_yaw_jump_rad) && max_yaw_jump_rad > 0, "LoopConfig",
             "max_yaw_jump_rad", max_yaw_jump_rad, "must be finite and > 0 rad");
}

void SearchConfig::validate() const {
  checkField(std::isfinite(semantic_range_m) && semantic_range_m >= 0 && semantic_range_m <= 50,
             "SearchConfig", "semantic_range_m", semantic_range_m,
             "must be in [0, 50] m (0 = the map's max_ray_length_m)");
  sighting.validate();
}

void PlannerConfig::validate() const {
  map.validate();
  priority.validate();
  perception.validate();
  frontier.validate();
  gain.validate();
  route.validate();
  path.validate();
  motion.validate();
  loop.validate();
  search.validate();
  // Not a key of its own: loadMethod / applyOverrides set it from priority.p_max; a config built
  // in code must keep the two equal.
  checkField(gain.diffusion.p_max == priority.p_max, "PlannerConfig", "gain.diffusion.p_max",
             gain.diffusion.p_max, "must equal priority.p_max (the one source of p_max)");
  checkField(frontier.min_coverage <= gain.evaluator.min_gain || gain.evaluator.gamma == 0,
             "PlannerConfig", "frontier.min_coverage", frontier.min_coverage,
             "must be <= gain.min_gain (I_min) when gamma > 0, or semantically hot viewpoints "
             "would be dropped before they are scored");
  // The semantic range extends the map's range; a shorter one would silently be the map's.
  checkField(search.semantic_range_m == 0 || search.semantic_range_m >= map.max_ray_length_m,
             "PlannerConfig", "search.semantic_range_m", search.semantic_range_m,
             "must be 0 (the map's range) or >= map.max_ray_length_m");
  if (search.expected_time) {
    checkField(gain.weighting == gain::GainWeighting::kBelief, "PlannerConfig",
               "search.expected_time", "true",
               "needs gain.weighting: belief (the clue part of the target belief)");
    checkField(route.objective == route::Objective::kWmlp, "PlannerConfig", "search.expected_time",
               "true", "needs route.objective: wmlp");
  }
}

namespace {

void readMap(ConfigNode& node, map::OccupancyConfig& c) {
  node.read("resolution_m", c.resolution_m);
  node.read("p_hit", c.p_hit);
  node.read("p_miss", c.p_miss);
  node.read("p_min", c.p_min);
  node.read("p_max", c.p_max);
  node.read("p_occ", c.p_occ);
  node.read("first_update_from_occupancy_threshold", c.first_update_from_occupancy_threshold);
  node.read("inflation_radius_m", c.inflation_radius_m);
  node.read("inflation_margin_voxels", c.inflation_margin_voxels);
  node.read("floor_is_solid", c.floor_is_solid);
  node.read("ceiling_is_solid", c.ceiling_is_solid);
  node.read("remember_obstacles", c.remember_obstacles);
  node.read("pixel_skip", c.pixel_skip);
  node.read("border_margin_px", c.border_margin_px);
  node.read("min_depth_m", c.min_depth_m);
  node.read("max_ray_length_m", c.max_ray_length_m);
  node.read("clear_no_return", c.clear_no_return);
  node.read("zero_depth_is_no_return", c.zero_depth_is_no_return);
  node.read("deduplicate_rays", c.deduplicate_rays);
  node.finish();
}

void readPriority(ConfigNode& node, map::PriorityConfig& c) {
  node.read("alpha", c.alpha);
  node.read("p_max", c.p_max);
  node.read("only_occupied", c.only_occupied);
  node.read("one_update_per_voxel", c.one_update_per_voxel);
  node.read("first_observation_from_zero", c.first_observation_from_zero);
  node.finish();
}

void readPerception(ConfigNode& node, perception::PriorityCloudFilterConfig& c) {
  node.read("voxel_leaf_m", c.voxel_leaf_m);
  std::string filter;
  if (node.read("outlier_filter", filter))
    c.outlier_filter = perception::parseOutlierFilter(filter, node.where("outlier_filter"));
  node.read("statistical_k", c.statistical_k);
  node.read("statistical_stddev_multiplier", c.statistical_stddev_multiplier);
  node.read("radius_m", c.radius_m);
  node.read("radius_min_neighbours", c.radius_min_neighbours);
  node.finish();
}

void readFrontier(ConfigNode& node, frontier::FrontierConfig& c) {
  node.read("min_cluster_size", c.min_cluster_size);
  node.read("min_height_m", c.min_height_m);
  node.read("split_threshold_m", c.split_threshold_m);
  node.read("downsample", c.downsample);
  node.read("downsample_leaf_m", c.downsample_leaf_m);
  node.read("viewpoint_min_radius_m", c.viewpoint_min_radius_m);
  node.read("viewpoint_max_radius_m", c.viewpoint_max_radius_m);
  node.read("viewpoint_radius_steps", c.viewpoint_radius_steps);
  double step_deg = c.viewpoint_angle_step_rad * 180.0 / kPi;
  if (node.read("viewpoint_angle_step_deg", step_deg))
    c.viewpoint_angle_step_rad = step_deg * kPi / 180.0;
  node.read("viewpoint_clearance_m", c.viewpoint_clearance_m);
  node.read("viewpoint_clearance_z_m", c.viewpoint_clearance_z_m);
  node.read("viewpoint_height_search_m", c.viewpoint_height_search_m);
  node.read("min_coverage", c.min_coverage);
  node.read("max_viewpoints_per_cluster", c.max_viewpoints_per_cluster);
  std::string yaw_rule;
  if (node.read("yaw_rule", yaw_rule))
    c.yaw_rule = frontier::parseYawRule(yaw_rule, node.where("yaw_rule"));
  std::string update;
  if (node.read("update", update))
    c.update = frontier::parseFrontierUpdate(update, node.where("update"));
  double yaw_step_deg = c.yaw_search_step_rad * 180.0 / kPi;
  if (node.read("yaw_search_step_deg", yaw_step_deg))
    c.yaw_search_step_rad = yaw_step_deg * kPi / 180.0;
  node.finish();
}

void readGain(ConfigNode& node, gain::GainConfig& c) {
  node.read("sigma_voxels", c.diffusion.sigma_voxels);
  node.read("window", c.diffusion.window);
  node.readVec3("local_half_extent_m", c.diffusion.local_half_extent_m);
  node.read("change_tolerance", c.diffusion.change_tolerance);
  node.read("gamma", c.evaluator.gamma);
  node.read("min_gain", c.evaluator.min_gain);
  node.read("recast_visibility", c.recast_visibility);
  node.read("rescore", c.rescore);
  std::string weighting;
  if (node.read("weighting", weighting))
    c.weighting = gain::parseGainWeighting(weighting, node.where("weighting"));
  if (auto belief = node.child("belief")) {
    belief->read("cell_m", c.belief.cell_m);
    belief->read("kernel_sigma_m", c.belief.kernel_sigma_m);
    belief->read("kernel_radius_m", c.belief.kernel_radius_m);
    belief->read("clue_mass", c.belief.clue_mass);
    belief->finish();
  }
  std::string mode;
  if (node.read("diffusion_mode", mode))
    c.diffusion.mode = gain::parseDiffusionMode(mode, node.where("diffusion_mode"));
  node.finish();
}

void readRoute(ConfigNode& node, RouteStageConfig& c) {
  std::string text;
  if (node.read("solver", text)) c.solver = route::parseSolverType(text);
  if (node.read("objective", text)) c.objective = route::parseObjective(text);
  node.read("max_rounds", c.stop.max_rounds);
  node.read("time_limit_ms", c.stop.time_limit_ms);
  node.read("max_rounds_without_improvement", c.stop.max_rounds_without_improvement);
  node.read("lns_max_destroy_fraction", c.solvers.lns.max_destroy_fraction);
  node.read("lns_acceptance_threshold", c.solvers.lns.acceptance_threshold);
  node.read("lns_use_or_opt", c.solvers.lns.use_or_opt);
  node.read("lns_use_swap", c.solvers.lns.use_swap);
  node.read("warm_start", c.warm_start);
  node.read("tsp_neighbours", c.solvers.tsp.neighbours);
  node.finish();
}

void readPath(ConfigNode& node, PathSearchConfig& c) {
  node.read("max_plan_length_m", c.max_plan_length_m);
  node.read("max_expansions", c.max_expansions);
  node.read("plan_max_expansions", c.plan_max_expansions);
  node.read("travel_time_max_expansions", c.travel_time_max_expansions);
  node.read("travel_time_lattice_step", c.travel_time_lattice_step);
  node.read("coarse_fallback_lattice_step", c.coarse_fallback_lattice_step);
  node.read("travel_time_update_expansions", c.travel_time_update_expansions);
  node.read("pocket_check_expansions", c.pocket_check_expansions);
  node.read("travel_time_retry_after_m", c.travel_time_retry_after_m);
  node.read("optimistic_costs", c.optimistic_costs);
  node.read("clear_of_unknown", c.clear_of_unknown);
  node.finish();
}

void readMotion(ConfigNode& node, motion::TrajectoryConfig& c) {
  node.read("max_speed_m_s", c.limits.max_speed_m_s);
  node.read("max_acceleration_m_s2", c.limits.max_acceleration_m_s2);
  node.read("max_yaw_rate_rad_s", c.limits.max_yaw_rate_rad_s);
  node.read("sample_period_s", c.sample_period_s);
  node.read("corner_blend_m", c.corner_blend_m);
  node.read("look_ahead_s", c.look_ahead_s);
  node.read("relax_time_s", c.relax_time_s);
  node.read("fly_through", c.fly_through);
  node.read("pass_tolerance_m", c.pass_tolerance_m);
  node.read("normal_share", c.normal_share);
  node.finish();
}

void readLoop(ConfigNode& node, LoopConfig& c) {
  node.read("target_pixel_fraction", c.target_pixel_fraction);
  node.read("no_frontier_iterations", c.no_frontier_iterations);
  node.read("max_unplanned_iterations", c.max_unplanned_iterations);
  node.read("stop_on_target", c.stop_on_target);
  node.read("replan_remaining_s", c.replan_remaining_s);
  node.read("replan_period_s", c.replan_period_s);
  node.read("goal_change_min_age_s", c.goal_change_min_age_s);
  node.read("start_horizon_s", c.start_horizon_s);
  node.read("collision_check_distance_m", c.collision_check_distance_m);
  node.read("observe_turn_rad", c.observe_turn_rad);
  node.read("unreachable_retry_s", c.unreachable_retry_s);
  node.read("max_pose_jump_m", c.max_pose_jump_m);
  node.read("max_yaw_jump_rad", c.max_yaw_jump_rad);
  node.finish();
}

void readSearch(ConfigNode& node, SearchConfig& c) {
  node.read("semantic_range_m", c.semantic_range_m);
  node.read("fallback_to_any_gain", c.fallback_to_any_gain);
  node.read("coverage_after_target", c.coverage_after_target);
  node.read("object_viewpoints", c.object_viewpoints);
  node.read("local_refinement", c.local_refinement);
  node.read("expected_time", c.expected_time);
  node.read("target_sightings", c.target_sightings);
  if (auto sighting = node.child("sighting")) {
    gain::TargetSightingConfig& t = c.sighting;
    sighting->read("belief", t.belief);
    sighting->read("min_pixels", t.min_pixels);
    sighting->read("range_m", t.range_m);
    sighting->read("merge_radius_m", t.merge_radius_m);
    sighting->read("close_range_m", t.close_range_m);
    sighting->read("max_age_s", t.max_age_s);
    sighting->read("approach_radius_m", t.approach_radius_m);
    sighting->read("ring_radii_m", t.ring_radii_m);
    sighting->read("height_offsets_m", t.height_offsets_m);
    sighting->read("num_azimuths", t.num_azimuths);
    sighting->read("image_margin", t.image_margin);
    sighting->finish();
  }
  node.finish();
}

template <typename Reader, typename Target>
void section(ConfigNode& root, const char* key, Reader reader, Target& target) {
  if (auto node = root.child(key)) reader(*node, target);
}

void applySections(PlannerConfig& config, ConfigNode& root) {
  root.read("method", config.method);
  section(root, "map", readMap, config.map);
  section(root, "priority", readPriority, config.priority);
  section(root, "perception", readPerception, config.perception);
  section(root, "frontier", readFrontier, config.frontier);
  section(root, "gain", readGain, config.gain);
  section(root, "route", readRoute, config.route);
  section(root, "path", readPath, config.path);
  section(root, "motion", readMotion, config.motion);
  section(root, "loop", readLoop, config.loop);
  section(root, "search", readSearch, config.search);
}

}  // namespace

void applyOverrides(PlannerConfig& config, ConfigNode& root, const std::string& scene_name) {
  applySections(config, root);
  if (auto per_scene = root.child("per_scene")) {
    for (const std::string& scene : per_scene->keys()) {
      auto scene_node = per_scene->child(scene);
      if (!scene_node) continue;
      if (scene == scene_name) {
        applySections(config, *scene_node);
        scene_node->finish();
      } else {
        // Still checked for unknown keys, on a throw-away copy.
        PlannerConfig scratch = config;
        applySections(scratch, *scene_node);
        scene_node->finish();
      }
    }
    per_scene->finish();
  }
  root.finish();
  config.gain.diffusion.p_max = config.priority.p_max;
}

namespace {

/// Resolves a method name (config/<name>.yaml) or a file path; throws naming the accepted names.
std::string methodPath(const std::string& name_or_file) {
  const auto names = methodNames();
  if (std::find(names.begin(), names.end(), name_or_file) != names.end()) {
    return configDirectory() + "/" + name_or_file + ".yaml";
  }
  if (!std::filesystem::exists(name_or_file)) {
    std::string accepted;
    for (const auto& n : names) accepted += (accepted.empty() ? "" : ", ") + n;
    fail("unknown method '", name_or_file, "' (built-in methods: ", accepted,
         "; or the path of a method YAML file)");
  }
  return name_or_file;
}

void applyFile(PlannerConfig& config, const std::string& path, const std::string& scene_name,
               int depth) {
  ConfigNode root = ConfigNode::loadFile(path);
  std::string base;
  if (root.read("base", base)) {
    // `base: NAME|FILE` starts from another method (relative paths: from this file's directory).
    if (depth >= 8) fail(root.where("base"), ": more than 8 nested base methods (a cycle?)");
    std::string base_path = base;
    const auto names = methodNames();
    if (std::find(names.begin(), names.end(), base) == names.end() &&
        std::filesystem::path(base).is_relative()) {
      base_path = (std::filesystem::path(path).parent_path() / base).string();
    }
    try {
      applyFile(config, methodPath(base_path), scene_name, depth + 1);
    } catch (const Error& e) {
      fail(root.where("base"), ": ", e.what());
    }
  }
  applyOverrides(config, root, scene_name);
}

}  // namespace

void applyOverridesFile(PlannerConfig& config, const std::string& path,
                        const std::string& scene_name) {
  applyFile(config, path, scene_name, 0);
}

std::vector<std::string> methodNames() {
  return {"stem", "stem-paper", "stem-original", "fuel-original", "fuel-complete", "greedy", "tsp"};
}

std::string configDirectory() {
  if (const char* dir = std::getenv("STEM_CONFIG_DIR"); dir != nullptr && *dir != '\0') return dir;
  return dataDirectory() + "/config";
}

PlannerConfig loadMethod(const std::string& name_or_file, const std::string& scene_name) {
  const std::string path = methodPath(name_or_file);
  PlannerConfig config;
  applyOverridesFile(config, path, scene_name);
  config.validate();
  return config;
}

PlannerConfig configForImageStride(const PlannerConfig& config, int stride) {
  PlannerConfig out = config;
  if (stride > 1) {
    out.map.pixel_skip = std::max(1, config.map.pixel_skip / stride);
    out.map.border_margin_px = (config.map.border_margin_px + stride - 1) / stride;
  }
  return out;
}

}  // namespace stem::planner
