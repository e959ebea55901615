#pragma once
// The simulator side of stem_sim_node behind core value types (C++17-clean; see planner_adapter.h
// for why): one sim::Episode configured exactly as `stem run` configures it
// (mission::episodeConfig). Not thread-safe.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/image.h"
#include "stem/core/pose.h"
#include "stem/core/trajectory_sample.h"

namespace stem::ros1 {

struct SimParams {
  std::string scene = "earthquake";  ///< built-in scene or scene file
  std::string method = "stem";       ///< for the render stride, limits and lambda_min
  std::string config;                ///< method overrides (optional)
  std::uint64_t seed = 0;
  double time_limit_s = 0.0;  ///< simulated [s]; 0 = 600 s
  bool stop_on_target = false;
  double camera_rate_hz = 10.0;
};

/// A rendered camera frame; pointers valid during the callback only.
struct SimFrame {
  double t_s = 0.0;
  Pose pose;                          ///< body pose (ground truth)
  Vec3 velocity_W = Vec3::Zero();     ///< [m/s]
  const DepthImage* depth = nullptr;  ///< [m], at 1/stride resolution
  const LabelImage* labels = nullptr;
};

/// The planner's answer to a frame.
struct SimCommand {
  /// A new reference trajectory (absolute times), or none = keep the current one.
  std::optional<std::vector<TrajectorySample>> trajectory;
  bool finished = false;  ///< the planner has nothing left to do
};

/// Ground-truth metrics of the episode (sim::EpisodeMetrics).
struct SimResult {
  std::string status;
  bool target_found = false;
  std::optional<double> time_to_target_s;
  bool exploration_finished = false;
  std::optional<double> exploration_time_s;
  double sim_time_s = 0.0;
  int frames = 0;
  double path_length_m = 0.0;
  int collisions = 0;
};

class SimAdapter {
 public:
  /// Loads scene and method; throws stem::Error naming the bad parameter or file.
  explicit SimAdapter(const SimParams& params);
  ~SimAdapter();
  SimAdapter(const SimAdapter&) = delete;
  SimAdapter& operator=(const SimAdapter&) = delete;

  std::string sceneName() const;
  std::string method() const;
  /// Full-resolution sensor intrinsics and the render stride (images are 1/stride of it).
  const CameraIntrinsics& fullCamera() const;
  int stride() const;
  /// Runs the episode; `planner` is called at every camera frame.
  SimResult run(const std::function<SimCommand(const SimFrame&)>& planner);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stem::ros1
