#pragma once
// Body pose from TF instead of odometry (stem_node ~pose_source: tf): the transform
// world_frame <- body_frame looked up at the image stamp in a tf2::BufferCore that the node fills
// from /tf and /tf_static. TF carries no velocity: the velocity is the finite difference of the
// TF positions over velocity_dt_s, v_W = (p_W(t) - p_W(t - velocity_dt_s)) / velocity_dt_s, with
// tf2's linear interpolation between samples, so for TF published at most every velocity_dt_s it
// is the difference quotient of the two TF samples that bracket the interval (the last two
// samples when t is a sample time). It is zero when t - velocity_dt_s is not in the buffer (the
// first frame). No roscore needed (tf2::BufferCore is plain C++): ros/test/tf_pose_source_test.cpp.

#include <tf2/buffer_core.h>

#include <string>

#include "pose_source.h"

namespace stem::ros1 {

struct TfPoseConfig {
  std::string world_frame = "world";     ///< target frame of the lookup (W)
  std::string body_frame = "base_link";  ///< source frame (B)
  /// A frame is dropped when the newest transform is older than its image by more than this [s]
  /// (stale TF); until then it waits for TF to reach the image stamp.
  double max_age_s = 0.5;
  double velocity_dt_s = 0.01;  ///< finite-difference interval of the velocity [s], > 0
  /// Throws stem::Error naming the field.
  void validate() const;
};

class TfPoseSource : public PoseSource {
 public:
  /// `buffer` must outlive this object.
  TfPoseSource(const tf2::BufferCore& buffer, TfPoseConfig config);
  PoseLookup at(double t_s, bool newer_frame_waiting) const override;

 private:
  const tf2::BufferCore& buffer_;
  TfPoseConfig config_;
};

/// Checks a transform before it goes into the buffer (tf2 itself only logs bad ones): non-empty
/// frame ids, then decodePose's checks (finite translation and rotation, quaternion of norm 1
/// within 1e-3). Returns the reason ("tf PARENT -> CHILD: ..."), empty when usable.
std::string checkTransform(const geometry_msgs::TransformStamped& transform);

}  // namespace stem::ros1
