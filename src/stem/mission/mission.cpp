#include "stem/mission/mission.h"

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"
#include "stem/core/random.h"
#include "stem/core/scaled_camera.h"
#include "stem/core/timer.h"

namespace stem::mission {

void PoseNoiseConfig::validate() const {
  constexpr const char* kOwner = "PoseNoiseConfig";
  auto check = [&](double v, const char* field, const char* unit) {
    checkField(std::isfinite(v) && v >= 0 && v < 10, kOwner, field, v,
               std::string("must be in [0, 10) ") + unit);
  };
  check(jitter_position_std_m, "jitter_position_std_m", "m");
  check(jitter_yaw_std_rad, "jitter_yaw_std_rad", "rad");
  check(drift_position_m_per_sqrt_s, "drift_position_m_per_sqrt_s", "m/sqrt(s)");
  check(drift_yaw_rad_per_sqrt_s, "drift_yaw_rad_per_sqrt_s", "rad/sqrt(s)");
}

std::vector<std::string> faultProfileNames() {
  return {"none",           "depth-noise", "dropout", "missed-detection", "label-confusion",
          "false-positive", "pose-noise",  "all"};
}

FaultProfile faultProfile(const std::string& name) {
  // The levels (docs/bench.md): a D455-like depth error (2 % of 4 m at 4 m), 5 % dropped pixels, a
  // detector that misses an object in one frame of five and confuses 2 % of the labelled pixels,
  // a false-positive blob in one frame of ten (radius 6 px of the rendered image, 0.44 % of a
  // 212 x 120 frame: below lambda_min, so a blob alone never counts as a detection), and a pose
  // estimate with 2 cm / 0.01 rad jitter and a drift of 5 cm / 0.017 rad (1 sigma) after 300 s.
  FaultProfile depth{"depth-noise", "depth std 0.005 m/m^2 * z^2", {}, {}};
  depth.sensor.depth_noise_std_per_m2 = 0.005;
  FaultProfile dropout{"dropout", "5 % of the pixels without depth", {}, {}};
  dropout.sensor.dropout_probability = 0.05;
  FaultProfile missed{"missed-detection", "each object missed with p 0.2 per frame", {}, {}};
  missed.sensor.missed_detection_probability = 0.2;
  FaultProfile confusion{
      "label-confusion", "2 % of the labelled pixels get a random label", {}, {}};
  confusion.sensor.label_confusion_probability = 0.02;
  FaultProfile blob{
      "false-positive", "a random-label disc of radius 6 px in 10 % of the frames", {}, {}};
  blob.sensor.false_positive_blob_probability = 0.1;
  blob.sensor.false_positive_blob_radius_px = 6.0;
  FaultProfile pose{"pose-noise",
                    "jitter 0.02 m / 0.01 rad per frame, drift 0.003 m/sqrt(s) / 0.001 rad/sqrt(s)",
                    {},
                    {}};
  pose.pose.jitter_position_std_m = 0.02;
  pose.pose.jitter_yaw_std_rad = 0.01;
  pose.pose.drift_position_m_per_sqrt_s = 0.003;
  pose.pose.drift_yaw_rad_per_sqrt_s = 0.001;
  if (name == "none") return FaultProfile{"none", "no fault", {}, {}};
  if (name == depth.name) return depth;
  if (name == dropout.name) return dropout;
  if (name == missed.name) return missed;
  if (name == confusion.name) return confusion;
  if (name == blob.name) return blob;
  if (name == pose.name) return pose;
  if (name == "all") {
    FaultProfile all{"all", "every fault above at once", {}, pose.pose};
    all.sensor.depth_noise_std_per_m2 = depth.sensor.depth_noise_std_per_m2;
    all.sensor.dropout_probability = dropout.sensor.dropout_probability;
    all.sensor.missed_detection_probability = missed.sensor.missed_detection_probability;
    all.sensor.label_confusion_probability = confusion.sensor.label_confusion_probability;
    all.sensor.false_positive_blob_probability = blob.sensor.false_positive_blob_probability;
    all.sensor.false_positive_blob_radius_px = blob.sensor.false_positive_blob_radius_px;
    return all;
  }
  std::string accepted;
  for (const auto& n : faultProfileNames()) accepted += (accepted.empty() ? "" : ", ") + n;
  fail("unknown fault profile '", name, "' (accepted: ", accepted, ")");
}

void MissionOptions::validate() const {
  checkField(time_limit_s >= 0 && std::isfinite(time_limit_s), "MissionOptions", "time_limit_s",
             time_limit_s, "must be >= 0 s (0 = default)");
  checkField(time_limit_default_s > 0 && std::isfinite(time_limit_default_s), "MissionOptions",
             "time_limit_default_s", time_limit_default_s, "must be > 0 s");
  checkField(camera_rate_hz >= 1 && camera_rate_hz <= 100, "MissionOptions", "camera_rate_hz",
             camera_rate_hz, "must be in [1, 100] Hz");
  checkField(render_stride >= 0 && render_stride <= 16, "MissionOptions", "render_stride",
             render_stride, "must be in [0, 16]");
  checkField(vehicle_radius_m >= 0 && vehicle_radius_m < 1, "MissionOptions", "vehicle_radius_m",
             vehicle_radius_m, "must be in [0, 1) m");
  checkField(start_disc_radius_m >= 0 && start_disc_radius_m < 5, "MissionOptions",
             "start_disc_radius_m", start_disc_radius_m, "must be in [0, 5) m");
  checkField(start_yaw_range_rad >= 0 && start_yaw_range_rad <= kPi, "MissionOptions",
             "start_yaw_range_rad", start_yaw_range_rad, "must be in [0, pi]");
  checkField(camera_offset_B.allFinite(), "MissionOptions", "camera_offset_B", "non-finite",
             "must be finite");
  camera.validate();
  noise.validate();
  pose_noise.validate();
}

LatencySummary summarise(std::vector<double> values_ms) {
  LatencySummary out;
  out.count = static_cast<int>(values_ms.size());
  if (values_ms.empty()) return out;
  std::sort(values_ms.begin(), values_ms.end());
  const auto quantile = [&](double q) {
    const double position = q * static_cast<double>(values_ms.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(position));
    const std::size_t hi = std::min(values_ms.size() - 1, lo + 1);
    return values_ms[lo] + (position - static_cast<double>(lo)) * (values_ms[hi] - values_ms[lo]);
  };
  out.median_ms = quantile(0.5);
  out.p95_ms = quantile(0.95);
  out.max_ms = values_ms.back();
  return out;
}

int renderStride(const planner::PlannerConfig& config, const MissionOptions& options) {
  return options.render_stride > 0 ? options.render_stride : config.map.pixel_skip;
}

sim::EpisodeConfig episodeConfig(const planner::PlannerConfig& config,
                                 const MissionOptions& options) {
  options.validate();
  sim::EpisodeConfig episode;
  CameraIntrinsics render_camera = scaledCamera(options.camera, renderStride(config, options));
  render_camera.max_range_m = config.map.max_ray_length_m;
  episode.camera_rate_hz = options.camera_rate_hz;
  episode.time_limit_s =
      options.time_limit_s > 0 ? options.time_limit_s : options.time_limit_default_s;
  episode.lambda_min = config.loop.target_pixel_fraction;
  episode.stop_when_found = options.stop_on_target;
  episode.seed = options.seed;
  episode.intrinsics = render_camera;
  episode.T_B_C = cameraMount(options.camera_offset_B);
  episode.render.noise = options.noise;
  episode.pose_noise_position_std_m = options.pose_noise.jitter_position_std_m;
  episode.pose_noise_yaw_std_rad = options.pose_noise.jitter_yaw_std_rad;
  episode.pose_drift_position_m_per_sqrt_s = options.pose_noise.drift_position_m_per_sqrt_s;
  episode.pose_drift_yaw_rad_per_sqrt_s = options.pose_noise.drift_yaw_rad_per_sqrt_s;
  episode.vehicle.radius_m = options.vehicle_radius_m;
  episode.vehicle.lag_time_constant_s = options.vehicle_lag_s;
  episode.vehicle.limits = config.motion.limits;
  return episode;
}

Mission::Mission(const sim::Scene& scene, const planner::PlannerConfig& config,
                 semantics::PriorityTable priorities, const MissionOptions& options)
    : scene_(scene), options_(options) {
  options_.validate();
  scene_.validate();
  result_.exploration_only = options_.exploration_only || scene_.targets.empty();
  if (result_.exploration_only) {
    // Nothing to find: the episode sees no target pixels and the planner declares none.
    scene_.targets.clear();
    scene_.target_label.clear();
  } else if (priorities.target() != scene_.target_label) {
    fail("scene '", scene_.name, "' searches for '", scene_.target_label,
         "' but the priority table's target is '", priorities.target(), "'");
  }
  planner::PlannerConfig planner_config =
      planner::configForImageStride(config, renderStride(config, options_));
  if (result_.exploration_only) planner_config.loop.detect_target = false;

  // Start pose, perturbed per trial when asked.
  if (options_.start_disc_radius_m > 0 || options_.start_yaw_range_rad > 0) {
    Random random(options_.seed ^ 0x5DEECE66DULL);
    const double r = options_.start_disc_radius_m * std::sqrt(random.uniform());
    const double a = random.uniform(-kPi, kPi);
    scene_.start.position_W += Vec3(r * std::cos(a), r * std::sin(a), 0.0);
    scene_.start.yaw_rad =
        wrapAngle(scene_.start.yaw_rad + random.uniform(-1.0, 1.0) * options_.start_yaw_range_rad);
    scene_.validate();
  }
  result_.start = scene_.start;
  result_.scene = scene_.name;
  result_.method = config.method;
  result_.seed = options_.seed;
  result_.time_limit_s =
      options_.time_limit_s > 0 ? options_.time_limit_s : options_.time_limit_default_s;

  const sim::EpisodeConfig episode = episodeConfig(config, options_);
  render_camera_ = episode.intrinsics;
  T_B_C_ = episode.T_B_C;
  episode_ = std::make_unique<sim::Episode>(scene_, episode);
  if (episode_->collisionChecker().sphereCollides(scene_.start.position_W,
                                                  options_.vehicle_radius_m)) {
    fail("scene '", scene_.name, "': the start pose ", scene_.start.toString(),
         " is inside or closer than ", options_.vehicle_radius_m, " m to an obstacle");
  }
  planner_ = std::make_unique<planner::SearchPlanner>(planner_config, scene_.map_bounds,
                                                      scene_.exploration_box, render_camera_,
                                                      T_B_C_, std::move(priorities), options_.seed);
}

Mission::~Mission() = default;

namespace {

/// The planner's trajectory as the simulator's reference (smooth Hermite evaluation).
sim::Trajectory toSimTrajectory(const motion::Trajectory& trajectory) {
  auto shared = std::make_shared<const motion::Trajectory>(trajectory);
  return sim::Trajectory([shared](double t) { return shared->at(t); }, trajectory.startTime(),
                         trajectory.endTime());
}

}  // namespace

const MissionResult& Mission::run() {
  Stopwatch wall;
  const double box_volume = scene_.exploration_box.size().prod();
  std::size_t last_records = 0;
  bool sent_any = false;
  const double clue_range_m = planner_->config().map.max_ray_length_m;
  std::vector<double> first_seen(scene_.labels().size() + 1, -1.0);  // by segmentation value

  const sim::PlannerCallback callback = [&](const sim::Observation& observation) {
    planner::SensorFrame sensor;
    sensor.t_s = observation.t_s;
    sensor.depth = &observation.frame->depth;
    sensor.labels = &observation.frame->labels;
    sensor.T_W_C = observation.T_W_C;
    sensor.body = observation.pose;
    sensor.velocity_W = observation.state.velocity_W;
    const planner::FrameResult frame_result = planner_->processFrame(sensor);
    if (!frame_result.message.empty() && result_.frame_messages.size() < 10) {
      result_.frame_messages.push_back(frame_result.message);
    }
    const LabelImage& labels = observation.frame->labels;
    const DepthImage& depth = observation.frame->depth;
    for (std::size_t k = 0; k < labels.size(); ++k) {
      const std::uint16_t value = labels.data()[k];
      if (value == kBackground || value >= first_seen.size() || first_seen[value] >= 0) continue;
      const float d = depth.data()[k];
      if (d > 0 && d <= clue_range_m) first_seen[value] = observation.t_s;
    }
    result_.trajectory.push_back({observation.t_s, observation.state.position_W,
                                  observation.state.yaw_rad, observation.state.velocity_W});
    const double known = planner_->occupancy().knownVolumeM3();
    result_.explored.push_back({observation.t_s, known, box_volume > 0 ? known / box_volume : 0.0});
    if (options_.progress) {
      MissionProgress progress;
      progress.t_s = observation.t_s;
      progress.explored_fraction = result_.explored.back().known_fraction;
      progress.clusters = static_cast<int>(planner_->frontiers().clusters().size());
      progress.nodes =
          planner_->planningRecords().empty() ? 0 : planner_->planningRecords().back().nodes;
      progress.target_found = planner_->targetFound();
      options_.progress(progress);
    }
    sim::PlannerCommand command;
    // A new plan is adopted whenever the planner ran an iteration that changed its trajectory.
    const bool planned = planner_->planningRecords().size() != last_records;
    if (options_.observer) options_.observer(observation, *planner_, planned);
    const bool replanned = planned || !sent_any;
    last_records = planner_->planningRecords().size();
    if (replanned && !planner_->trajectory().empty()) {
      command.trajectory = toSimTrajectory(planner_->trajectory());
      sent_any = true;
    }
    command.exploration_finished = planner_->finished();
    return command;
  };
  const sim::EpisodeMetrics metrics =
      episode_->run(callback, [this](double) { return planner_->occupancy().knownVolumeM3(); });

  for (std::size_t value = 1; value < first_seen.size(); ++value) {
    if (first_seen[value] >= 0)
      result_.first_seen_s.emplace_back(scene_.labels().name(value - 1), first_seen[value]);
  }
  result_.frames = metrics.frames;
  result_.rejected_frames = planner_->rejectedFrames();
  result_.depth_only_frames = planner_->depthOnlyFrames();
  result_.target_found = metrics.target_found;
  if (metrics.target_found) result_.time_to_target_s = metrics.time_to_target_s;
  result_.exploration_complete = metrics.exploration_finished &&
                                 planner_->status() == planner::SearchStatus::kExplorationComplete;
  result_.exploration_time_s =
      std::isfinite(metrics.exploration_time_s) ? metrics.exploration_time_s : metrics.sim_time_s;
  result_.path_length_m = metrics.path_length_m;
  result_.collisions = static_cast<int>(metrics.collisions.size());
  result_.limit_violations = static_cast<int>(metrics.violations.size());
  result_.violations = metrics.violations;
  result_.collision_events = metrics.collisions;
  for (const auto& v : metrics.violations) {
    double& peak = v.kind == sim::LimitKind::kVelocity       ? result_.max_speed_m_s
                   : v.kind == sim::LimitKind::kAcceleration ? result_.max_acceleration_m_s2
                                                             : result_.max_yaw_rate_rad_s;
    peak = std::max(peak, v.peak);
  }
  for (std::size_t i = 1; i < result_.trajectory.size(); ++i) {
    const auto& a = result_.trajectory[i - 1];
    const auto& b = result_.trajectory[i];
    result_.max_speed_m_s = std::max(result_.max_speed_m_s, b.velocity_W.norm());
    const double dt = b.t_s - a.t_s;
    if (dt > 0) {
      result_.max_acceleration_m_s2 =
          std::max(result_.max_acceleration_m_s2, (b.velocity_W - a.velocity_W).norm() / dt);
      result_.max_yaw_rate_rad_s =
          std::max(result_.max_yaw_rate_rad_s, std::abs(wrapAngle(b.yaw_rad - a.yaw_rad)) / dt);
    }
  }
  result_.explored_fraction =
      result_.explored.empty() ? 0.0 : result_.explored.back().known_fraction;

  // Planning latencies per iteration and per stage.
  std::vector<double> planning, iteration, gain, route, motion, map, semantics, frontier;
  for (const auto& record : planner_->planningRecords()) {
    planning.push_back(record.timings.planning_ms());
    iteration.push_back(record.timings.total_ms());
    frontier.push_back(record.timings.frontier_ms);  // updated in planning iterations only
    gain.push_back(record.timings.gain_ms);
    route.push_back(record.timings.route_ms);
    motion.push_back(record.timings.motion_ms);
    if (record.outcome == planner::PlanOutcome::kPlanned && record.path_rule == "blocked")
      ++result_.plans_near_unknown;
  }
  for (const auto& timings : planner_->frameTimings()) {
    map.push_back(timings.map_ms);
    semantics.push_back(timings.semantics_ms);
  }
  result_.planning_iterations = static_cast<int>(planning.size());
  result_.voxel_memory_bytes = planner_->voxelMemoryBytes();
  result_.planning = summarise(planning);
  result_.iteration = summarise(iteration);
  result_.stages = {{"map", summarise(map)},           {"semantics", summarise(semantics)},
                    {"frontier", summarise(frontier)}, {"gain", summarise(gain)},
                    {"route", summarise(route)},       {"motion", summarise(motion)}};
  result_.wall_time_s = wall.elapsedSeconds();
  return result_;
}

}  // namespace stem::mission
