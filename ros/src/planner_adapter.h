#pragma once
// The planner side of stem_node behind a small interface of core value types. Why a firewall:
// ROS 1's generated message headers do not compile as C++20 (they use std::allocator<void>::rebind,
// removed in C++20), and stem's planner headers need C++20 (std::span). So the ROS translation
// units are C++17 and see only this header and core value types; planner_adapter.cpp (C++20)
// owns the SearchPlanner. Not thread-safe; one thread drives it.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/grid.h"
#include "stem/core/image.h"
#include "stem/core/pose.h"
#include "stem/core/trajectory_sample.h"
#include "stem/core/types.h"

namespace stem::ros1 {

/// What stem_node reads from its private parameters (docs/ros.md).
struct PlannerParams {
  std::string method = "stem";  ///< built-in method or method YAML file
  std::string config;           ///< YAML overrides (optional)
  /// Scene (built-in name or file): map bounds, exploration box and label set from it. Empty: the
  /// boxes below and labels_file (or the default label set).
  std::string scene;
  std::string priorities;  ///< built-in table or YAML file; empty = by scene family
  std::string labels_file;
  AlignedBox map_bounds{Vec3(-10, -10, -0.5), Vec3(10, 10, 3.0)};          ///< [m, W]
  AlignedBox exploration_box{Vec3(-9.5, -9.5, 0.0), Vec3(9.5, 9.5, 2.5)};  ///< [m, W]
  std::uint64_t seed = 0;
  bool stop_on_target = false;
  Vec3 camera_offset_B = Vec3(0.065, 0.0, 0.065);  ///< camera position on the body [m]
  /// Priority mode: PlannerFrame::labels holds per-pixel priorities 0 .. pMax() (decodePriority)
  /// instead of segmentation values. The planner then uses the identity table (priority p is
  /// its own label "priority_p", the target is "priority_<p_max>"), so the priority mask equals the
  /// input and the target is detected from the pixels at p_max; a label image L and its priority
  /// image priorityImage(L) drive the planner alike when no other label of the table has p_max.
  bool priority_input = false;
};

/// One frame for the planner: images as they arrived, body pose from odometry.
struct PlannerFrame {
  double t_s = 0.0;
  const DepthImage* depth = nullptr;
  const LabelImage* labels = nullptr;       ///< segmentation values, or priorities in priority mode
  Transform T_W_B = Transform::Identity();  ///< full body rotation (camera pose = T_W_B * T_B_C)
  Pose body;
  Vec3 velocity_W = Vec3::Zero();  ///< [m/s]
};

/// Wall-clock stage times of one frame [ms]: map, semantics, frontier, gain, route, motion.
using StageTimes = std::array<double, 6>;
inline const std::array<const char*, 6> kStageNames = {"map",  "semantics", "frontier",
                                                       "gain", "route",     "motion"};

struct PlannerOutcome {
  std::string frame;     ///< integrated, depth_only or rejected (planner::FrameStatus)
  std::string message;   ///< why, when not integrated
  bool planned = false;  ///< a planning iteration ran in this frame
  StageTimes timings{};
};

/// Planner state for visualisation, world frame W [m].
struct PlannerView {
  double voxel_m = 0.1;
  std::vector<Vec3> occupied;      ///< centres of occupied voxels in the exploration box
  std::vector<Vec3> frontier;      ///< centres of the frontier voxels of the clusters
  std::vector<double> frontier_d;  ///< their diffusion value D normalised to [0, 1]
  struct Node {
    Vec3 position_W;
    double yaw_rad;
    double gain;
  };
  std::vector<Node> nodes;          ///< planner nodes (viewpoints) with their gain
  std::vector<Node> tour;           ///< the tour in visiting order
  std::vector<AlignedBox> objects;  ///< semantic objects (object_viewpoints on), else empty
};

class PlannerAdapter {
 public:
  /// Loads the method, overrides, scene / boxes and priority table; throws stem::Error naming the
  /// bad parameter or file.
  explicit PlannerAdapter(const PlannerParams& params);
  ~PlannerAdapter();
  PlannerAdapter(const PlannerAdapter&) = delete;
  PlannerAdapter& operator=(const PlannerAdapter&) = delete;

  std::string method() const;
  std::string target() const;
  std::size_t labelCount() const;
  /// Largest priority of the table (the method's priority.p_max); the target's priority.
  int pMax() const;
  bool priorityInput() const;
  /// The priority image of a label image under the configured table (background 0).
  PriorityMask priorityImage(const LabelImage& labels) const;
  const Transform& T_B_C() const;

  /// Creates the planner for images with these intrinsics, sampled at 1/stride of the sensor
  /// (the config's pixel skip is divided by stride, as `stem run` does). Once.
  void start(const CameraIntrinsics& image_camera, int stride);
  bool started() const;

  /// Requires started(). Never throws for bad frames (the outcome says why).
  PlannerOutcome process(const PlannerFrame& frame);
  /// The trajectory samples to follow (absolute times); empty before the first plan.
  const std::vector<TrajectorySample>& trajectory() const;
  /// State of the trajectory at t_s (clamped); requires a non-empty trajectory.
  TrajectorySample trajectoryAt(double t_s) const;
  /// searching, found or complete.
  std::string searchState() const;
  bool finished() const;
  std::optional<double> targetFoundTime() const;
  int rejectedFrames() const;
  std::size_t planningIterations() const;
  PlannerView view() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stem::ros1
