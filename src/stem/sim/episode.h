#pragma once
// Episode runner: fixed simulation step, camera frames at the camera rate, a planner callback
// (observation in, trajectory out) and the paper's metrics. The planner is a std::function, so the
// search loop plugs in without the simulator depending on it. Single-threaded and deterministic
// for a seed (rendering may use threads; its output does not depend on them).

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "stem/core/camera.h"
#include "stem/sim/renderer.h"
#include "stem/sim/scene.h"
#include "stem/sim/vehicle.h"

namespace stem::sim {

struct EpisodeConfig {
  double sim_step_s = 0.01;      ///< vehicle and collision step (100 Hz); a whole number of ns
  double camera_rate_hz = 15.0;  ///< sensor frames (the Gazebo D455 model: 15 Hz)
  double time_limit_s = 600.0;   ///< episode ends here at the latest (status kTimeLimit)
  double lambda_min = 0.01;      ///< target found when its pixel fraction >= this (paper 0.01)
  bool stop_when_found = false;  ///< end at t* instead of waiting for exploration to finish
  double explored_volume_rate_hz = 1.0;  ///< explored-volume callback rate (the original: 1 Hz)
  std::uint64_t seed = 0;                ///< seeds sensor and pose noise
  /// Pose noise of the observation (not of the rendering, not of the flight): the observed pose is
  /// the true pose plus a drift plus a jitter. Jitter: Gaussian, drawn per frame, std of each
  /// position axis [m] and of the yaw [rad], from the second frame on (the first frame is the
  /// estimator's origin, exact). 0 = ground-truth poses.
  double pose_noise_position_std_m = 0.0;
  double pose_noise_yaw_std_rad = 0.0;
  /// Drift: a random walk started at zero, advanced at every frame by a Gaussian step of std
  /// rate * sqrt(dt) per position axis [m / sqrt(s)] and for the yaw [rad / sqrt(s)] (dt = time
  /// since the previous frame), so its std after t seconds is rate * sqrt(t). 0 = no drift.
  double pose_drift_position_m_per_sqrt_s = 0.0;
  double pose_drift_yaw_rad_per_sqrt_s = 0.0;
  CameraIntrinsics intrinsics;                             ///< D455 at 848 x 480
  Transform T_B_C = cameraMount(Vec3(0.065, 0.0, 0.065));  ///< camera on the body (original mount)
  RenderConfig render;
  VehicleConfig vehicle;
  void validate() const;
};

/// What the planner sees at a camera frame. Pointers are valid during the callback only.
struct Observation {
  double t_s = 0.0;
  int frame_index = 0;
  Pose pose;  ///< body pose as estimated (ground truth + optional pose noise)
  VehicleState state;
  Transform T_W_C = Transform::Identity();  ///< camera pose from `pose` and T_B_C
  const CameraIntrinsics* intrinsics = nullptr;
  const RenderedFrame* frame =
      nullptr;  ///< depth, labels (and object ids: ground truth, do not use to plan)
};

/// The planner's answer. No trajectory = keep flying the current one.
struct PlannerCommand {
  std::optional<Trajectory> trajectory;
  bool exploration_finished = false;  ///< the planner has nothing left to explore (t_f)
};
using PlannerCallback = std::function<PlannerCommand(const Observation&)>;
/// Known volume inside the exploration box at time t [m^3] (e.g. from the planner's map).
using ExploredVolumeCallback = std::function<double(double t_s)>;

enum class EpisodeStatus { kExplorationFinished, kTargetFound, kTimeLimit };
const char* toString(EpisodeStatus status);

struct CollisionEvent {
  double t_s = 0.0;
  Vec3 position_W = Vec3::Zero();
  ObjectId object = kNoObject;
  std::string object_name;
};

/// Metrics of one episode (paper section V): times from the episode start.
struct EpisodeMetrics {
  EpisodeStatus status = EpisodeStatus::kTimeLimit;
  bool target_found = false;
  double time_to_target_s = std::numeric_limits<double>::quiet_NaN();  ///< t*
  bool exploration_finished = false;
  double exploration_time_s = std::numeric_limits<double>::quiet_NaN();  ///< t_f
  double sim_time_s = 0.0;
  double path_length_m = 0.0;
  int frames = 0;
  double max_target_fraction = 0.0;        ///< of the true (noise-free) labels
  std::vector<CollisionEvent> collisions;  ///< one per contact (entering collision)
  std::vector<LimitViolation> violations;
  std::vector<std::pair<double, double>> explored_volume;  ///< (t [s], volume [m^3])
  /// (t [s], fraction) per frame. Success is ground truth: the fraction is measured on the true
  /// labels, before sensor noise (a false-positive blob never "finds" the target, a missed
  /// detection never hides it from the metric; the planner sees the noisy frame).
  std::vector<std::pair<double, double>> target_fraction;
  std::string summary() const;
};

/// Runs one episode on a scene. The scene must outlive the Episode.
class Episode {
 public:
  Episode(const Scene& scene, EpisodeConfig config = {});
  EpisodeMetrics run(const PlannerCallback& planner, const ExploredVolumeCallback& explored = {});
  const Renderer& renderer() const { return renderer_; }
  const CollisionChecker& collisionChecker() const { return checker_; }
  const EpisodeConfig& config() const { return config_; }

 private:
  const Scene& scene_;
  EpisodeConfig config_;
  Renderer renderer_;
  CollisionChecker checker_;
};

/// A scripted planner for tests and demos: at the first frame it returns a rest-to-rest trajectory
/// through `waypoints` (from the current pose) within `limits`, and reports exploration finished
/// once that trajectory has been flown.
PlannerCallback makeWaypointPlanner(std::vector<Pose> waypoints, MotionLimits limits = {});

}  // namespace stem::sim
