#pragma once
// Where stem_node takes the body pose of a frame from: the odometry topic (OdometryBuffer) or TF
// (TfPoseSource, tf_pose_source.h). The frame assembler asks a PoseSource for the state at each
// image stamp; the answer is a state, "wait" (the data for this stamp may still arrive) or a drop
// with a reason. No roscore needed: unit-tested in ros/test/frame_assembler_test.cpp and
// ros/test/tf_pose_source_test.cpp. Not thread-safe.

#include <cstddef>
#include <deque>
#include <string>

#include "conversions.h"

namespace stem::ros1 {

struct PoseLookup {
  enum class Status { kFound, kWait, kDrop };
  Status status = Status::kWait;
  BodyState body;      ///< kFound: the state at the image stamp
  std::string kind;    ///< kDrop: short stable key (logged once per kind)
  std::string reason;  ///< kDrop: the full message
};

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  /// The body state at image stamp t_s [s]. `newer_frame_waiting`: a newer complete image pair
  /// waits behind this one (a source that has no data at all then drops instead of waiting).
  virtual PoseLookup at(double t_s, bool newer_frame_waiting) const = 0;
};

/// Odometry messages, nearest stamp within max_offset_s.
struct OdometryBufferConfig {
  /// Largest |t_odometry - t_image| of the pose given to a frame [s].
  double max_offset_s = 0.02;
  /// A frame is dropped at once when the newest odometry is older than its image by more than
  /// this [s] (stale odometry); between max_offset_s and this it waits for odometry.
  double max_age_s = 0.5;
  std::size_t capacity = 400;  ///< odometry messages kept
};

class OdometryBuffer : public PoseSource {
 public:
  explicit OdometryBuffer(OdometryBufferConfig config = {}) : config_(config) {}
  /// Inserts in stamp order (an older message is inserted in place); keeps `capacity`.
  void add(const BodyState& state);
  PoseLookup at(double t_s, bool newer_frame_waiting) const override;

 private:
  OdometryBufferConfig config_;
  std::deque<BodyState> states_;  ///< ascending stamps
};

}  // namespace stem::ros1
