#pragma once
// A simulated search mission: the simulator (scene, semantic RGB-D renderer, ground-truth collision
// checks) drives one SearchPlanner until exploration is complete, the target is found (with
// stop_on_target) or the time limit. This is what `stem run`, `stem bench`, the integration tests
// and the mission benchmark execute.
//
// Module placement: ARCHITECTURE.md lists the episode runner under sim/. stem keeps sim/ free of
// planner code (the simulator is the ground truth the planner is tested against and must not
// depend on it), so the glue lives in this small module: planner <- mission, sim <- mission <-
// apps.
//
// The simulation itself is sim::Episode: its Vehicle tracks the planner's reference trajectory
// (100 Hz steps), measures what was flown and records every excess of v_max, a_max or omega_max;
// its CollisionChecker counts contacts of the vehicle sphere with the true geometry; the target
// counts as found when its segmented pixel fraction reaches lambda_min. The camera renders at
// camera_rate_hz.
// For speed the renderer samples only the pixels the map uses: with a pixel skip s the camera is
// rendered at 1/s resolution (intrinsics scaled by 1/s) and the planner integrates every pixel of
// that image, which samples the same rays as skipping s pixels of the full image (up to the
// half-pixel offset of the scaled principal point). The target pixel fraction is measured on the
// same sampled image.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stem/planner/search_planner.h"
#include "stem/semantics/priority_table.h"
#include "stem/sim/episode.h"
#include "stem/sim/renderer.h"
#include "stem/sim/scene.h"

namespace stem::mission {

/// Reported after every frame of a mission.
struct MissionProgress {
  double t_s = 0.0;
  double explored_fraction = 0.0;
  int clusters = 0;
  int nodes = 0;
  bool target_found = false;
};

/// Pose-estimate faults (sim::EpisodeConfig): the planner sees the true pose plus a drift (random
/// walk, std rate * sqrt(t)) plus a per-frame jitter, exact at the first frame (the estimator's
/// origin); the vehicle flies the commanded trajectory in the true world.
struct PoseNoiseConfig {
  double jitter_position_std_m = 0.0;        ///< per frame and axis [m]
  double jitter_yaw_std_rad = 0.0;           ///< per frame [rad]
  double drift_position_m_per_sqrt_s = 0.0;  ///< random-walk rate per axis [m / sqrt(s)]
  double drift_yaw_rad_per_sqrt_s = 0.0;     ///< random-walk rate of the yaw [rad / sqrt(s)]
  bool enabled() const {
    return jitter_position_std_m > 0 || jitter_yaw_std_rad > 0 || drift_position_m_per_sqrt_s > 0 ||
           drift_yaw_rad_per_sqrt_s > 0;
  }
  void validate() const;
};

/// A named sensor-fault level of `stem bench --preset robustness` (docs/bench.md states the levels
/// and why): sensor faults of the rendered frames and pose faults of the observation. Each fault
/// draws from its own stream of the episode seed, so "none" is the fault-free episode bit for bit.
struct FaultProfile {
  std::string name;
  std::string description;  ///< the levels in words, for reports
  sim::SensorNoiseConfig sensor;
  PoseNoiseConfig pose;
};
/// none, depth-noise, dropout, missed-detection, label-confusion, false-positive, pose-noise, all.
std::vector<std::string> faultProfileNames();
/// Throws stem::Error listing the accepted names for an unknown profile.
FaultProfile faultProfile(const std::string& name);

struct MissionOptions {
  std::uint64_t seed = 0;
  /// Simulated time limit [s]; 0 = the default limit (time_limit_default_s).
  double time_limit_s = 0.0;
  double time_limit_default_s = 600.0;
  double camera_rate_hz = 10.0;                    ///< frames per simulated second
  Vec3 camera_offset_B = Vec3(0.065, 0.0, 0.065);  ///< camera position in the body frame [m]
  CameraIntrinsics camera;                         ///< full-resolution intrinsics (D455 848 x 480)
  /// Render at 1/render_stride resolution (0 = the map's pixel skip; 1 = full resolution).
  int render_stride = 0;
  /// Radius of the vehicle sphere for ground-truth collision counting [m]. The default equals the
  /// map's obstacle inflation (0.2 m), so a contact means the planner flew closer to a true surface
  /// than its own safety margin.
  double vehicle_radius_m = 0.2;
  /// First-order tracking lag of the vehicle [s] (0 = exact tracking of the reference).
  double vehicle_lag_s = 0.0;
  /// Start-pose perturbation of a trial (bench): uniform in a disc of this radius [m] and a yaw
  /// range of +- this [rad], drawn from the seed. 0 = the scene's exact start pose.
  double start_disc_radius_m = 0.0;
  double start_yaw_range_rad = 0.0;
  sim::SensorNoiseConfig noise;
  PoseNoiseConfig pose_noise;
  bool stop_on_target = false;
  /// Explore without a target (`--no-target`): the scene's target objects are ignored, the
  /// mission runs until exploration is complete or the time limit. A scene without a target
  /// object is always run this way.
  bool exploration_only = false;
  /// Called after every frame (progress display); may be empty.
  std::function<void(const MissionProgress&)> progress;
  /// Read-only observer of the planner, called after every frame with that frame's observation;
  /// `planned` is true when a planning iteration ran in it (e.g. the episode recorder). It must
  /// not change the mission; may be empty.
  std::function<void(const sim::Observation&, const planner::SearchPlanner&, bool planned)>
      observer;

  void validate() const;
};

struct TrajectoryRow {
  double t_s = 0;
  Vec3 position_W = Vec3::Zero();
  double yaw_rad = 0;
  Vec3 velocity_W = Vec3::Zero();
};

struct ExploredRow {
  double t_s = 0;
  double known_m3 = 0;
  double known_fraction = 0;  ///< of the exploration box volume
};

struct LatencySummary {
  double median_ms = 0, p95_ms = 0, max_ms = 0;
  int count = 0;
};
/// Median / p95 / max of a sample (zeros for an empty sample).
LatencySummary summarise(std::vector<double> values_ms);

struct MissionResult {
  std::string scene;
  std::string method;
  std::uint64_t seed = 0;
  /// True when the mission had no target (MissionOptions::exploration_only or a scene without
  /// one): target_found is then false and the result is the exploration (t_f, coverage, path).
  bool exploration_only = false;
  bool target_found = false;
  std::optional<double> time_to_target_s;
  bool exploration_complete = false;
  double exploration_time_s = 0.0;  ///< when exploration completed, else the end of the mission
  double time_limit_s = 0.0;
  double path_length_m = 0.0;
  int collisions = 0;        ///< entries of the vehicle sphere into collision geometry
  int limit_violations = 0;  ///< intervals of flight exceeding v_max, a_max or omega_max
  std::vector<sim::LimitViolation> violations;
  std::vector<sim::CollisionEvent> collision_events;
  double max_speed_m_s = 0, max_acceleration_m_s2 = 0, max_yaw_rate_rad_s = 0;
  double explored_fraction = 0.0;  ///< known fraction of the exploration box at the end
  int frames = 0;
  /// Frames the planner rejected or integrated as depth only (SearchPlanner::processFrame), with
  /// the messages of the first few (the simulator's frames are well formed: 0 unless a pose jump
  /// or an input fault).
  int rejected_frames = 0;
  int depth_only_frames = 0;
  std::vector<std::string> frame_messages;
  int planning_iterations = 0;
  /// Planned iterations whose path could not keep the vehicle radius from unknown space
  /// (PlanningRecord::path_rule "blocked"; PathSearchConfig::clear_of_unknown).
  int plans_near_unknown = 0;
  double wall_time_s = 0.0;
  /// Bytes of the planner's per-voxel arrays at the end (SearchPlanner::voxelMemoryBytes).
  std::size_t voxel_memory_bytes = 0;
  LatencySummary planning;   ///< per planning iteration (frontier update + gain + route + motion)
  LatencySummary iteration;  ///< per planning iteration including that frame's map/frontier update
  std::vector<std::pair<std::string, LatencySummary>>
      stages;  ///< per stage: map, semantics over every frame; frontier, gain, route, motion over
               ///< planning iterations
  /// Per scene label seen during the mission: the first time [s] one of its pixels had a valid
  /// depth within the map's ray range (where the planner turns it into priorities), ascending
  /// label order. Shows when each semantic clue could first influence the plan.
  std::vector<std::pair<std::string, double>> first_seen_s;
  Pose start;
  std::vector<TrajectoryRow> trajectory;
  std::vector<ExploredRow> explored;
};

/// Render stride of a mission: options.render_stride, or the map's pixel skip when 0.
int renderStride(const planner::PlannerConfig& config, const MissionOptions& options);
/// The simulator configuration a Mission runs for `config` and `options`: camera rendered at
/// 1/renderStride resolution (range = the map's ray length), the method's dynamic limits and
/// lambda_min, the faults and the time limit. Shared with the ROS simulator node (ros/), so both
/// fly the same episode. Throws stem::Error for invalid options.
sim::EpisodeConfig episodeConfig(const planner::PlannerConfig& config,
                                 const MissionOptions& options);

class Mission {
 public:
  /// Validates the scene (must have a target), the options and the config; throws stem::Error
  /// before anything runs, e.g. for a start pose inside an obstacle.
  Mission(const sim::Scene& scene, const planner::PlannerConfig& config,
          semantics::PriorityTable priorities, const MissionOptions& options);
  ~Mission();

  /// Runs the whole episode and returns its result (also kept in result()).
  const MissionResult& run();
  const MissionResult& result() const { return result_; }
  const planner::SearchPlanner& planner() const { return *planner_; }
  /// The scene as flown (with the trial's start pose).
  const sim::Scene& scene() const { return scene_; }

 private:
  sim::Scene scene_;
  MissionOptions options_;
  CameraIntrinsics render_camera_;
  Transform T_B_C_;
  std::unique_ptr<sim::Episode> episode_;
  std::unique_ptr<planner::SearchPlanner> planner_;
  MissionResult result_;
};

}  // namespace stem::mission
