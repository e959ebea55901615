#pragma once
// Pairs the asynchronous topics of stem_node into planner frames: a depth image and a semantic
// image (labels or priorities) with the same stamp, the camera model, and the body state at that
// stamp from a PoseSource (the odometry nearest to the stamp, or TF). Every image stamp
// ends as exactly one frame or one drop with a reason (the node acknowledges each stamp on its
// status topic). No ROS types: unit-tested without a roscore (ros/test/frame_assembler_test.cpp).
// Not thread-safe; the node calls it from its single callback thread.

#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "conversions.h"
#include "pose_source.h"

namespace stem::ros1 {

struct AssemblerConfig {
  /// Largest |t_odometry - t_image| of the pose given to a frame [s].
  double max_odometry_offset_s = 0.02;
  /// A frame is dropped at once when the newest odometry is older than its image by more than
  /// this [s] (stale odometry); between max_odometry_offset_s and this it waits for odometry.
  double max_odometry_age_s = 0.5;
  std::size_t odometry_buffer = 400;  ///< odometry messages kept
  std::size_t max_pending = 8;        ///< image stamps waiting for their partner or pose
  /// Topic of the semantic image in messages and drop kinds: "labels" or "priority".
  std::string semantic_topic = "labels";
  /// Throws stem::Error naming the field.
  void validate() const;
};

/// A complete frame, ready for SearchPlanner::processFrame.
struct AssembledFrame {
  double t_s = 0.0;  ///< image stamp [s]
  DepthImage depth;
  LabelImage labels;  ///< segmentation values, or priorities (decodePriority) in priority mode
  CameraIntrinsics camera;  ///< intrinsics of the images as they arrived
  int stride = 1;           ///< CameraInfo binning
  BodyState body;           ///< body state at t_s from the pose source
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
  /// `poses`: where body states come from; null = the odometry given to addOdometry (nearest
  /// within max_odometry_offset_s). A given source must outlive the assembler.
  explicit FrameAssembler(AssemblerConfig config = {}, const PoseSource* poses = nullptr);

  void setCamera(const CameraModel& camera) { camera_ = camera; }
  bool hasCamera() const { return camera_.has_value(); }
  /// Odometry for the built-in pose source (ignored by frames when another source was given).
  void addOdometry(const BodyState& state) { odometry_.add(state); }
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
  /// "label" or "priority", for messages.
  std::string semanticName() const {
    return config_.semantic_topic == "labels" ? "label" : config_.semantic_topic;
  }

  AssemblerConfig config_;
  std::optional<CameraModel> camera_;
  OdometryBuffer odometry_;
  const PoseSource* poses_ = nullptr;  ///< &odometry_ or the source given to the constructor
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
