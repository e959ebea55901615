#pragma once
// Message conversion between ROS 1 and the middleware-free core. Pure functions: no node handle,
// no roscore, so they are unit-tested directly (ros/test/conversions_test.cpp).
//
// Error policy: decoders return an empty string on success, otherwise the reason the message was
// not usable (the caller drops the frame and logs the reason once). They never throw.
//
// Frames: the world frame W is the odometry's header frame (z up), the body frame B its child
// frame (x forward, y left, z up); images are in the optical frame C (z forward, x right, y down).

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <trajectory_msgs/MultiDOFJointTrajectory.h>

#include <string>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/image.h"
#include "stem/core/pose.h"
#include "stem/core/trajectory_sample.h"

namespace stem::ros1 {

/// Times [s] <-> ROS stamps (integer nanoseconds). toStamp rounds to the nearest nanosecond
/// (t_s >= 0; negative or non-finite times give stamp 0); stampSeconds is the double nearest to
/// the stamp's nanoseconds / 1e9 (correctly rounded, not ros::Time::toSec's sec + nsec * 1e-9),
/// so a time that is the nearest double of a nanosecond value survives toStamp and stampSeconds
/// unchanged (and every stamp survives stampSeconds and toStamp).
ros::Time toStamp(double t_s);
double stampSeconds(const ros::Time& stamp);

/// Depth image: 16UC1 / mono16 in millimetres (0 = no return) or 32FC1 in metres; little-endian,
/// row stride `step` >= width * pixel size. `out` is resized to the image.
std::string decodeDepth(const sensor_msgs::Image& msg, DepthImage& out);
/// Label image of segmentation values (0 background, label index + 1): mono8 / 8UC1 or
/// mono16 / 16UC1.
std::string decodeLabels(const sensor_msgs::Image& msg, LabelImage& out);
/// Priority image: mono8 / 8UC1, per pixel the semantic priority of the core's scale, 0 = no
/// semantic information, 1 .. p_max (p_max = the method's priority.p_max, 8 by default; the target
/// has p_max). Pixels above p_max reject the image, naming the count, the first pixel and the
/// range. `out` holds the priorities as values (decodePriority's LabelImage is what
/// PlannerAdapter takes in priority mode, see PlannerParams::priority_input).
std::string decodePriority(const sensor_msgs::Image& msg, int p_max, LabelImage& out);
sensor_msgs::Image encodePriority(const PriorityMask& priority, const std_msgs::Header& header);
/// 32FC1 depth [m] and mono16 labels, as the simulator publishes them.
sensor_msgs::Image encodeDepth(const DepthImage& depth, const std_msgs::Header& header);
sensor_msgs::Image encodeLabels(const LabelImage& labels, const std_msgs::Header& header);

/// Camera model of a CameraInfo: the pinhole K of the full-resolution sensor and the binning
/// (images arrive at 1/binning resolution, sensor_msgs convention). Only undistorted images are
/// accepted (D empty or all zero; rectify first).
struct CameraModel {
  CameraIntrinsics full;  ///< K and size of the full-resolution sensor
  int stride = 1;         ///< binning_x == binning_y (0 in the message means 1)
  /// Intrinsics of the images as they arrive (full scaled by 1/stride).
  CameraIntrinsics image() const;
};
std::string decodeCameraInfo(const sensor_msgs::CameraInfo& msg, CameraModel& out);
/// CameraInfo for `full` intrinsics published at 1/stride resolution.
sensor_msgs::CameraInfo encodeCameraInfo(const CameraIntrinsics& full, int stride,
                                         const std_msgs::Header& header);

/// Vehicle state of an Odometry message: pose of B in W, velocity in W (the message's twist is in
/// the child frame B, as nav_msgs specifies).
struct BodyState {
  double t_s = 0.0;                         ///< header stamp [s]
  Transform T_W_B = Transform::Identity();  ///< full rotation (roll and pitch kept)
  Pose pose;                                ///< position and yaw of T_W_B
  Vec3 velocity_W = Vec3::Zero();           ///< [m/s]
};
/// Pose part of a BodyState (T_W_B and pose; t_s and velocity untouched) from a pose of B in W.
/// Rejects non-finite positions and orientations and quaternions whose norm is not within 1e-3
/// of 1; reasons start with `what` ("odometry", "tf").
std::string decodePose(const geometry_msgs::Pose& pose, const std::string& what, BodyState& out);
/// Rejects non-finite positions, orientations, velocities, and quaternions whose norm is not
/// within 1e-3 of 1.
std::string decodeOdometry(const nav_msgs::Odometry& msg, BodyState& out);
nav_msgs::Odometry encodeOdometry(double t_s, const Pose& pose, const Vec3& velocity_W,
                                  const std::string& world_frame, const std::string& body_frame);

/// Quaternion of a rotation by yaw about +z, and the yaw of a quaternion (its rotation's heading).
geometry_msgs::Quaternion yawToQuaternion(double yaw_rad);
double quaternionToYaw(const geometry_msgs::Quaternion& q);
/// Yaw-only pose -> T_W_B exactly as Pose::toTransform when roll and pitch are zero (x = y = 0 in
/// the quaternion), else the full rotation.
Transform bodyTransform(const geometry_msgs::Pose& pose);

/// The planner's trajectory as a MultiDOFJointTrajectory of one joint "base_link": header stamp =
/// time of the first sample, per point: position and yaw (transform), velocity and yaw rate
/// (twist.linear, twist.angular.z) [W, SI units], time_from_start = toStamp(t) - header stamp in
/// integer nanoseconds, so a point's stamp + time_from_start is toStamp of its time.
trajectory_msgs::MultiDOFJointTrajectory encodeTrajectory(
    const std::vector<TrajectorySample>& samples, const std::string& world_frame);
/// Inverse of encodeTrajectory: a point's time is stampSeconds(header stamp + time_from_start),
/// summed in integer nanoseconds (nanosecond times round-trip exactly). Rejects empty, non-finite
/// or decreasing trajectories and points before time 0. Points that the message's nanosecond
/// times put at (or within 1 us before) the previous point are dropped.
std::string decodeTrajectory(const trajectory_msgs::MultiDOFJointTrajectory& msg,
                             std::vector<TrajectorySample>& out);
/// A position setpoint (PoseStamped, stamp t_s) of one trajectory sample.
geometry_msgs::PoseStamped encodeSetpoint(const TrajectorySample& sample, double t_s,
                                          const std::string& world_frame);

}  // namespace stem::ros1
