#include "stem/mission/mission.h"

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"
#include "stem/core/random.h"
#include "stem/core/timer.h"

namespace stem::mission {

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

namespace {

CameraIntrinsics scaledCamera(const CameraIntrinsics& camera, int stride) {
  if (stride <= 1) return camera;
  CameraIntrinsics out = camera;
  const double s = 1.0 / stride;
  out.width = camera.width / stride;
  out.height = camera.height / stride;
  out.fx = camera.fx * s;
  out.fy = camera.fy * s;
  // Pixel k of the scaled image samples full-resolution pixel k * stride.
  out.cx = camera.cx * s;
  out.cy = camera.cy * s;
  return out;
}

}  // namespace

Mission::Mission(const sim::Scene& scene, const planner::PlannerConfig& config,
                 PriorityTable priorities, const MissionOptions& options)
    : scene_(scene), options_(options) {
  options_.validate();
  scene_.validate();
  if (scene_.targets.empty()) {
    fail("scene '", scene_.name, "': no target object; a search mission needs one (target.label '",
         scene_.target_label, "' matched no object)");
  }
  if (priorities.target() != scene_.target_label) {
    fail("scene '", scene_.name, "' searches for '", scene_.target_label,
         "' but the priority table's target is '", priorities.target(), "'");
  }
  planner::PlannerConfig planner_config = config;
  const int stride = options_.render_stride > 0 ? options_.render_stride : config.map.pixel_skip;
  render_camera_ = scaledCamera(options_.camera, stride);
  render_camera_.max_range_m = config.map.max_ray_length_m;
  if (stride > 1) {
    planner_config.map.pixel_skip = std::max(1, config.map.pixel_skip / stride);
    planner_config.map.border_margin_px = (config.map.border_margin_px + stride - 1) / stride;
  }
  T_B_C_ = cameraMount(options_.camera_offset_B);

  // Start pose, perturbed per trial when asked.
  Pose start = scene_.start;
  if (options_.start_disc_radius_m > 0 || options_.start_yaw_range_rad > 0) {
    Random random(options_.seed ^ 0x5DEECE66DULL);
    const double r = options_.start_disc_radius_m * std::sqrt(random.uniform());
    const double a = random.uniform(-kPi, kPi);
    start.position_W += Vec3(r * std::cos(a), r * std::sin(a), 0.0);
    start.yaw_rad = wrapAngle(start.yaw_rad + random.uniform(-1.0, 1.0) * options_.start_yaw_range_rad);
  }
  result_.start = start;

  renderer_ = std::make_unique<sim::Renderer>(scene_);
  collisions_ = std::make_unique<sim::CollisionChecker>(scene_);
  if (collisions_->sphereCollides(start.position_W, std::max(options_.vehicle_radius_m, 0.05))) {
    fail("scene '", scene_.name, "': the start pose ", start.toString(),
         " is inside or touching an obstacle");
  }
  planner_ = std::make_unique<planner::SearchPlanner>(planner_config, scene_.map_bounds,
                                                      scene_.exploration_box, render_camera_,
                                                      T_B_C_, std::move(priorities), options_.seed);
  result_.scene = scene_.name;
  result_.method = config.method;
  result_.seed = options_.seed;
  result_.time_limit_s = options_.time_limit_s > 0 ? options_.time_limit_s : options_.time_limit_default_s;
}

Mission::~Mission() = default;

const MissionResult& Mission::run() {
  Stopwatch wall;
  const double dt = 1.0 / options_.camera_rate_hz;
  const double box_volume = scene_.exploration_box.size().prod();
  const motion::MotionLimits& limits = planner_->config().motion.limits;
  Random noise_rng(options_.seed ^ 0xA5A5A5A5ULL);
  sim::RenderedFrame frame;

  Pose body = result_.start;
  Vec3 velocity = Vec3::Zero();
  bool in_collision = false;
  TrajectoryRow previous{0.0, body.position_W, body.yaw_rad, Vec3::Zero()};
  const int num_frames = static_cast<int>(std::floor(result_.time_limit_s / dt + 1e-9)) + 1;
  for (int k = 0; k < num_frames; ++k) {
    const double t = k * dt;
    // Vehicle state: the reference trajectory at t (hold the start before the first plan).
    if (!planner_->trajectory().empty()) {
      const motion::TrajectorySample s = planner_->trajectory().at(t);
      body = Pose{s.position_W, s.yaw_rad};
      velocity = s.velocity_W;
    }
    const TrajectoryRow row{t, body.position_W, body.yaw_rad, velocity};
    if (k > 0) {
      const double step = (row.position_W - previous.position_W).norm();
      result_.path_length_m += step;
      const double speed = row.velocity_W.norm();
      const double acceleration = (row.velocity_W - previous.velocity_W).norm() / dt;
      const double yaw_rate = std::abs(wrapAngle(row.yaw_rad - previous.yaw_rad)) / dt;
      result_.max_speed_m_s = std::max(result_.max_speed_m_s, speed);
      result_.max_acceleration_m_s2 = std::max(result_.max_acceleration_m_s2, acceleration);
      result_.max_yaw_rate_rad_s = std::max(result_.max_yaw_rate_rad_s, yaw_rate);
      // 1% tolerance for the finite differences of the sampled reference.
      if (speed > limits.max_speed_m_s * 1.01 || acceleration > limits.max_acceleration_m_s2 * 1.01 ||
          yaw_rate > limits.max_yaw_rate_rad_s * 1.01) {
        ++result_.limit_violations;
      }
      const bool colliding =
          collisions_->segmentHit(previous.position_W, row.position_W).has_value() ||
          collisions_->sphereCollides(row.position_W, options_.vehicle_radius_m);
      if (colliding && !in_collision) ++result_.collisions;
      in_collision = colliding;
    }
    result_.trajectory.push_back(row);
    previous = row;

    const Transform T_W_C = body.toTransform() * T_B_C_;
    renderer_->render(render_camera_, T_W_C, frame, options_.noise.enabled() ? &noise_rng : nullptr);
    planner::SensorFrame sensor;
    sensor.t_s = t;
    sensor.depth = &frame.depth;
    sensor.labels = &frame.labels;
    sensor.T_W_C = T_W_C;
    sensor.body = body;
    sensor.velocity_W = velocity;
    planner_->processFrame(sensor);
    ++result_.frames;

    const double known = planner_->occupancy().knownVolumeM3();
    result_.explored.push_back({t, known, box_volume > 0 ? known / box_volume : 0.0});
    if (options_.progress) {
      MissionProgress progress;
      progress.t_s = t;
      progress.explored_fraction = result_.explored.back().known_fraction;
      progress.clusters = static_cast<int>(planner_->frontiers().clusters().size());
      progress.nodes = planner_->planningRecords().empty() ? 0 : planner_->planningRecords().back().nodes;
      progress.target_found = planner_->targetFound();
      options_.progress(progress);
    }
    result_.exploration_time_s = t;
    if (planner_->finished()) break;
  }

  result_.target_found = planner_->targetFound();
  result_.time_to_target_s = planner_->targetFoundTime();
  result_.exploration_complete =
      planner_->status() == planner::SearchStatus::kExplorationComplete;
  result_.explored_fraction = result_.explored.empty() ? 0.0 : result_.explored.back().known_fraction;

  // Planning latencies per iteration and per stage.
  std::vector<double> planning, iteration, gain, route, motion, map, semantics, frontier;
  for (const auto& record : planner_->planningRecords()) {
    planning.push_back(record.timings.planning_ms());
    iteration.push_back(record.timings.total_ms());
    gain.push_back(record.timings.gain_ms);
    route.push_back(record.timings.route_ms);
    motion.push_back(record.timings.motion_ms);
  }
  for (const auto& timings : planner_->frameTimings()) {
    map.push_back(timings.map_ms);
    semantics.push_back(timings.semantics_ms);
    frontier.push_back(timings.frontier_ms);
  }
  result_.planning_iterations = static_cast<int>(planning.size());
  result_.planning = summarise(planning);
  result_.iteration = summarise(iteration);
  result_.stages = {{"map", summarise(map)},           {"semantics", summarise(semantics)},
                    {"frontier", summarise(frontier)}, {"gain", summarise(gain)},
                    {"route", summarise(route)},       {"motion", summarise(motion)}};
  result_.wall_time_s = wall.elapsedSeconds();
  return result_;
}

}  // namespace stem::mission
