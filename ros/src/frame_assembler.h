#pragma once
// Pairs the asynchronous topics of stem_node into planner frames: a depth image and a label image
// with the same stamp, the camera model, and the odometry nearest to that stamp. Every image stamp
// ends as exactly one frame or one drop with a reason (the node acknowledges each stamp on its
// status topic). No ROS types: unit-tested without a roscore (ros/test/frame_assembler_test.cpp).
// Not thread-safe; the node calls it from its single callback thread.

#include <cstddef>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "conversions.h"

namespace stem::ros1 {

struct AssemblerConfig {
  /// Largest |t_odometry - t_image| of the pose given to a frame [s].
  double max_odometry_offset_s = 0.02;
  /// A frame is dropped at once when the newest odometry is older than its image by more than
  /// this [s] (stale odometry); between max_odometry_offset_s and this it waits for odometry.
  double max_odometry_age_s = 0.5;
  std::size_t odometry_buffer = 400;  ///< odometry messages kept
  std::size_t max_pending = 8;        ///< image stamps waiting for their partner or odometry
  /// Throws stem::Error naming the field.
  void validate() const;
};

/// A complete frame, ready for SearchPlanner::processFrame.
struct AssembledFrame {
  double t_s = 0.0;  ///< image stamp [s]
  DepthImage depth;
  LabelImage labels;
  CameraIntrinsics camera;  ///< intrinsics of the images as they arrived
  int stride = 1;           ///< CameraInfo binning
  BodyState body;           ///< odometry nearest to t_s
};

/// A frame that cannot be used. `kind` is a short stable key (log once per kind), `reason` the
/// full message.
struct DroppedFrame {
  double t_s = 0.0;
  std::string kind;
  std::string reason;
};

class FrameAssembler {
 public:
  explicit FrameAssembler(AssemblerConfig config = {});

  void setCamera(const CameraModel& camera) { camera_ = camera; }
  bool hasCamera() const { return camera_.has_value(); }
  void addOdometry(const BodyState& state);
  void addDepth(double t_s, DepthImage depth);
  void addLabels(double t_s, LabelImage labels);
  /// The image of stamp t_s could not be decoded: its frame is dropped (the partner image, if it
  /// comes later, is discarded).
  void addBadImage(double t_s, std::string kind, std::string reason);

  struct Output {
    std::vector<AssembledFrame> frames;  ///< oldest first
    std::vector<DroppedFrame> dropped;
  };
  /// Frames that became complete and drops decided since the last call.
  Output poll();

 private:
  struct Entry {
    std::optional<DepthImage> depth;
    std::optional<LabelImage> labels;
  };
  void drop(double t_s, std::string kind, std::string reason, Output& out);
  bool isDone(double t_s) const { return done_.count(t_s) > 0; }

  AssemblerConfig config_;
  std::optional<CameraModel> camera_;
  std::deque<BodyState> odometry_;  ///< ascending stamps
  std::map<double, Entry> pending_;
  std::set<double> done_;  ///< recent stamps already answered (bounded)
  Output early_;           ///< drops decided outside poll()
};

/// True the first time a key is seen ("log once per reason").
class OnceFilter {
 public:
  bool first(const std::string& key) { return seen_.insert(key).second; }

 private:
  std::set<std::string> seen_;
};

}  // namespace stem::ros1
