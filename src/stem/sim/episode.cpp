#include "stem/sim/episode.h"

#include <cmath>
#include <memory>
#include <sstream>

#include "stem/core/error.h"
#include "stem/core/random.h"

namespace stem::sim {

void EpisodeConfig::validate() const {
  constexpr const char* kOwner = "EpisodeConfig";
  // The clock counts whole nanoseconds (Episode::run).
  checkField(std::isfinite(sim_step_s) && sim_step_s >= 1e-9 && sim_step_s <= 0.1 &&
                 std::abs(sim_step_s * 1e9 - std::round(sim_step_s * 1e9)) < 1e-6,
             kOwner, "sim_step_s", sim_step_s,
             "must be in [1e-9, 0.1] s and a whole number of nanoseconds");
  checkField(
      std::isfinite(camera_rate_hz) && camera_rate_hz > 0 && 1.0 / camera_rate_hz >= sim_step_s,
      kOwner, "camera_rate_hz", camera_rate_hz, "must be > 0 and at most 1 / sim_step_s");
  checkField(std::isfinite(time_limit_s) && time_limit_s > 0, kOwner, "time_limit_s", time_limit_s,
             "must be finite and > 0 s");
  checkField(lambda_min > 0 && lambda_min <= 1, kOwner, "lambda_min", lambda_min,
             "must be in (0, 1]");
  checkField(explored_volume_rate_hz > 0 && std::isfinite(explored_volume_rate_hz), kOwner,
             "explored_volume_rate_hz", explored_volume_rate_hz, "must be finite and > 0");
  checkField(std::isfinite(pose_noise_position_std_m) && pose_noise_position_std_m >= 0, kOwner,
             "pose_noise_position_std_m", pose_noise_position_std_m, "must be finite and >= 0 m");
  checkField(std::isfinite(pose_noise_yaw_std_rad) && pose_noise_yaw_std_rad >= 0, kOwner,
             "pose_noise_yaw_std_rad", pose_noise_yaw_std_rad, "must be finite and >= 0 rad");
  checkField(
      std::isfinite(pose_drift_position_m_per_sqrt_s) && pose_drift_position_m_per_sqrt_s >= 0,
      kOwner, "pose_drift_position_m_per_sqrt_s", pose_drift_position_m_per_sqrt_s,
      "must be finite and >= 0 m/sqrt(s)");
  checkField(std::isfinite(pose_drift_yaw_rad_per_sqrt_s) && pose_drift_yaw_rad_per_sqrt_s >= 0,
             kOwner, "pose_drift_yaw_rad_per_sqrt_s", pose_drift_yaw_rad_per_sqrt_s,
             "must be finite and >= 0 rad/sqrt(s)");
  checkField(T_B_C.matrix().allFinite(), kOwner, "T_B_C", "non-finite", "must be finite");
  intrinsics.validate();
  render.validate();
  vehicle.validate();
}

const char* toString(EpisodeStatus status) {
  switch (status) {
    case EpisodeStatus::kExplorationFinished:
      return "exploration_finished";
    case EpisodeStatus::kTargetFound:
      return "target_found";
    case EpisodeStatus::kTimeLimit:
      return "time_limit";
  }
  return "?";
}

std::string EpisodeMetrics::summary() const {
  std::ostringstream out;
  out << "status " << toString(status) << ", sim time " << sim_time_s << " s, frames " << frames;
  out << "\n  target found: " << (target_found ? "yes" : "no");
  if (target_found) out << ", t* = " << time_to_target_s << " s";
  out << " (max fraction " << max_target_fraction << ")";
  out << "\n  exploration finished: " << (exploration_finished ? "yes" : "no");
  if (exploration_finished) out << ", t_f = " << exploration_time_s << " s";
  out << "\n  path length " << path_length_m << " m, collisions " << collisions.size()
      << ", limit violations " << violations.size();
  if (!explored_volume.empty())
    out << "\n  explored volume at end " << explored_volume.back().second << " m^3";
  return out.str();
}

Episode::Episode(const Scene& scene, EpisodeConfig config)
    : scene_(scene),
      config_((config.validate(), std::move(config))),
      renderer_(scene,
                [](RenderConfig render) {
                  render.noise = SensorNoiseConfig{};  // applied per fault stream in run()
                  return render;
                }(config_.render)),
      checker_(scene) {
  scene_.validate();
}

EpisodeMetrics Episode::run(const PlannerCallback& planner,
                            const ExploredVolumeCallback& explored) {
  if (!planner) fail("Episode::run: no planner callback");
  EpisodeMetrics metrics;
  Vehicle vehicle(config_.vehicle, scene_.start, 0.0);
  // Every fault draws from its own stream derived from the seed (SensorNoiseStreams, and the two
  // pose streams); nothing is drawn from a stream whose fault is off.
  const SensorNoiseConfig& sensor_noise = config_.render.noise;
  SensorNoiseStreams noise_streams(config_.seed);
  Random pose_rng = Random(config_.seed).split(2);
  Random drift_rng = Random(config_.seed).split(106);
  const bool jitter = config_.pose_noise_position_std_m > 0 || config_.pose_noise_yaw_std_rad > 0;
  const bool drift =
      config_.pose_drift_position_m_per_sqrt_s > 0 || config_.pose_drift_yaw_rad_per_sqrt_s > 0;
  Vec3 drift_position = Vec3::Zero();
  double drift_yaw = 0.0, last_frame_t = 0.0;
  const SegmentationValue target_value = scene_.targetValue();
  const double radius = config_.vehicle.radius_m;
  // Integer step counters avoid drift: frame k at step round(k * period / dt). The clock counts
  // integer nanoseconds, t = (step * dt_ns) / 1e9 (correctly rounded), so every time is the double
  // of a whole number of nanoseconds: what a ROS stamp carries exactly (docs/ros.md).
  const double dt = config_.sim_step_s;
  const std::int64_t dt_ns = std::llround(dt * 1e9);
  const auto steps_total = static_cast<std::int64_t>(std::floor(config_.time_limit_s / dt + 1e-9));
  const double frame_period = 1.0 / config_.camera_rate_hz;
  const double volume_period = 1.0 / config_.explored_volume_rate_hz;
  std::int64_t next_frame = 0, next_volume = 0;
  int frame_count = 0, volume_count = 0;
  bool in_contact = false;
  RenderedFrame frame;
  auto frameStep = [&](int k) {
    return static_cast<std::int64_t>(std::llround(k * frame_period / dt));
  };
  auto volumeStep = [&](int k) {
    return static_cast<std::int64_t>(std::llround(k * volume_period / dt));
  };

  for (std::int64_t step = 0;; ++step) {
    const double t = static_cast<double>(step * dt_ns) / 1e9;
    if (step > 0) {
      const Vec3 before = vehicle.state().position_W;
      vehicle.step(dt);
      const Vec3 after = vehicle.state().position_W;
      // Contact: the sphere touches geometry now, or the straight move since the last step
      // crossed a surface (a jump longer than the radius).
      auto near = checker_.nearest(after, radius);
      bool contact = near.object != kNoObject;
      if (!contact && (after - before).norm() > radius) {
        if (auto hit = checker_.segmentHit(before, after)) {
          contact = true;
          near.object = hit->object;
        }
      }
      if (contact && !in_contact) {
        metrics.collisions.push_back({t, after, near.object, scene_.object(near.object).name});
      }
      in_contact = contact;
    }
    if (explored && step == next_volume) {
      metrics.explored_volume.emplace_back(t, explored(t));
      next_volume = volumeStep(++volume_count);
    }
    bool finished = false;
    if (step == next_frame) {
      const Transform T_W_C = vehicle.state().pose().toTransform() * config_.T_B_C;
      renderer_.render(config_.intrinsics, T_W_C, frame);
      const double fraction =
          target_value == kBackground ? 0.0 : pixelFraction(frame.labels, target_value);
      renderer_.applyNoise(sensor_noise, frame, noise_streams);
      metrics.target_fraction.emplace_back(t, fraction);
      metrics.max_target_fraction = std::max(metrics.max_target_fraction, fraction);
      if (!metrics.target_found && fraction >= config_.lambda_min) {
        metrics.target_found = true;
        metrics.time_to_target_s = t;
      }
      Observation obs;
      obs.t_s = t;
      obs.frame_index = frame_count;
      obs.state = vehicle.state();
      obs.pose = obs.state.pose();
      obs.T_W_C = T_W_C;
      if (drift) {
        const double root_dt = std::sqrt(std::max(0.0, t - last_frame_t));
        const double sp = config_.pose_drift_position_m_per_sqrt_s * root_dt;
        drift_position +=
            Vec3(drift_rng.normal(0, sp), drift_rng.normal(0, sp), drift_rng.normal(0, sp));
        drift_yaw += drift_rng.normal(0, config_.pose_drift_yaw_rad_per_sqrt_s * root_dt);
        obs.pose.position_W += drift_position;
        obs.pose.yaw_rad = wrapAngle(obs.pose.yaw_rad + drift_yaw);
      }
      // The estimate is exact at the first frame (the estimator's origin, as a VIO system starts
      // at its own origin): the first plan starts where the vehicle really is, and the error
      // is drift + jitter relative to that origin. (A vehicle that flies the commanded trajectory
      // in the true world would otherwise jump by the first jitter when the first plan arrives.)
      if (jitter && frame_count > 0) {
        const double sp = config_.pose_noise_position_std_m;
        obs.pose.position_W +=
            Vec3(pose_rng.normal(0, sp), pose_rng.normal(0, sp), pose_rng.normal(0, sp));
        obs.pose.yaw_rad =
            wrapAngle(obs.pose.yaw_rad + pose_rng.normal(0, config_.pose_noise_yaw_std_rad));
      }
      if (drift || jitter) obs.T_W_C = obs.pose.toTransform() * config_.T_B_C;
      last_frame_t = t;
      obs.intrinsics = &config_.intrinsics;
      obs.frame = &frame;
      PlannerCommand command = planner(obs);
      if (command.trajectory) vehicle.setTrajectory(std::move(*command.trajectory));
      if (command.exploration_finished) {
        metrics.exploration_finished = true;
        metrics.exploration_time_s = t;
        metrics.status = EpisodeStatus::kExplorationFinished;
        finished = true;
      }
      ++frame_count;
      next_frame = frameStep(frame_count);
    }
    metrics.sim_time_s = t;
    if (!finished && metrics.target_found && config_.stop_when_found) {
      metrics.status = EpisodeStatus::kTargetFound;
      finished = true;
    }
    if (!finished && step >= steps_total) {
      metrics.status = EpisodeStatus::kTimeLimit;
      finished = true;
    }
    if (finished) break;
  }
  metrics.frames = frame_count;
  metrics.path_length_m = vehicle.pathLength();
  metrics.violations = vehicle.violations();
  return metrics;
}

PlannerCallback makeWaypointPlanner(std::vector<Pose> waypoints, MotionLimits limits) {
  limits.validate();
  auto end_time = std::make_shared<double>(std::numeric_limits<double>::quiet_NaN());
  return [waypoints = std::move(waypoints), limits, end_time](const Observation& obs) {
    PlannerCommand command;
    if (std::isnan(*end_time)) {
      std::vector<Pose> path{obs.pose};
      path.insert(path.end(), waypoints.begin(), waypoints.end());
      Trajectory trajectory =
          Trajectory::throughWaypoints(path, obs.t_s, limits.max_speed_m_s,
                                       limits.max_acceleration_m_s2, limits.max_yaw_rate_rad_s);
      *end_time = trajectory.empty() ? obs.t_s : trajectory.endTime();
      command.trajectory = std::move(trajectory);
    }
    command.exploration_finished = obs.t_s >= *end_time;
    return command;
  };
}

}  // namespace stem::sim
