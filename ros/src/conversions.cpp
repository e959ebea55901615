#include "conversions.h"

#include <sensor_msgs/image_encodings.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "stem/core/scaled_camera.h"

namespace stem::ros1 {
namespace {

namespace enc = sensor_msgs::image_encodings;

constexpr int kMaxImageSide = 16384;

/// Checks size, endianness and row stride of an image with `bytes_per_pixel`.
std::string checkLayout(const sensor_msgs::Image& msg, std::size_t bytes_per_pixel) {
  std::ostringstream why;
  if (msg.width == 0 || msg.height == 0 || msg.width > kMaxImageSide ||
      msg.height > kMaxImageSide) {
    why << "image size " << msg.width << " x " << msg.height << " outside [1, " << kMaxImageSide
        << "]";
    return why.str();
  }
  if (msg.is_bigendian && bytes_per_pixel > 1) return "big-endian image data is not supported";
  const std::size_t row = static_cast<std::size_t>(msg.width) * bytes_per_pixel;
  if (msg.step < row) {
    why << "row step " << msg.step << " B is smaller than width * pixel size = " << row << " B";
    return why.str();
  }
  const std::size_t need = static_cast<std::size_t>(msg.step) * (msg.height - 1) + row;
  if (msg.data.size() < need) {
    why << "image data has " << msg.data.size() << " B, its size and step need " << need << " B";
    return why.str();
  }
  return {};
}

/// Copies row-strided pixels of type `In` into `out`, converting each with `convert`.
template <typename In, typename Out, typename Convert>
void copyPixels(const sensor_msgs::Image& msg, Image<Out>& out, Convert convert) {
  out = Image<Out>(static_cast<int>(msg.width), static_cast<int>(msg.height));
  for (std::uint32_t v = 0; v < msg.height; ++v) {
    const std::uint8_t* row = msg.data.data() + static_cast<std::size_t>(v) * msg.step;
    for (std::uint32_t u = 0; u < msg.width; ++u) {
      In value;
      std::memcpy(&value, row + u * sizeof(In), sizeof(In));
      out.at(static_cast<int>(u), static_cast<int>(v)) = convert(value);
    }
  }
}

template <typename Pixel>
sensor_msgs::Image encodeRaw(const Image<Pixel>& image, const std_msgs::Header& header,
                             const std::string& encoding) {
  sensor_msgs::Image msg;
  msg.header = header;
  msg.width = static_cast<std::uint32_t>(image.width());
  msg.height = static_cast<std::uint32_t>(image.height());
  msg.encoding = encoding;
  msg.is_bigendian = 0;
  msg.step = static_cast<std::uint32_t>(image.width() * sizeof(Pixel));
  msg.data.resize(image.size() * sizeof(Pixel));
  if (!image.empty()) std::memcpy(msg.data.data(), image.data(), msg.data.size());
  return msg;
}

bool finite(const geometry_msgs::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

ros::Time toStamp(double t_s) {
  ros::Time stamp;
  if (!(t_s >= 0) || !(t_s < 4294967295.0)) return stamp;
  stamp.fromNSec(static_cast<std::uint64_t>(std::llround(t_s * 1e9)));
  return stamp;
}

double stampSeconds(const ros::Time& stamp) { return static_cast<double>(stamp.toNSec()) / 1e9; }

std::string decodeDepth(const sensor_msgs::Image& msg, DepthImage& out) {
  if (msg.encoding == enc::TYPE_16UC1 || msg.encoding == enc::MONO16) {
    if (auto why = checkLayout(msg, 2); !why.empty()) return "depth: " + why;
    copyPixels<std::uint16_t>(msg, out,
                              [](std::uint16_t mm) { return static_cast<float>(mm) * 0.001f; });
    return {};
  }
  if (msg.encoding == enc::TYPE_32FC1) {
    if (auto why = checkLayout(msg, 4); !why.empty()) return "depth: " + why;
    copyPixels<float>(msg, out, [](float m) { return m; });
    return {};
  }
  return "depth: encoding '" + msg.encoding + "' not supported (16UC1 or mono16 in mm, 32FC1 in m)";
}

std::string decodeLabels(const sensor_msgs::Image& msg, LabelImage& out) {
  if (msg.encoding == enc::MONO8 || msg.encoding == enc::TYPE_8UC1) {
    if (auto why = checkLayout(msg, 1); !why.empty()) return "labels: " + why;
    copyPixels<std::uint8_t>(msg, out, [](std::uint8_t l) { return std::uint16_t{l}; });
    return {};
  }
  if (msg.encoding == enc::MONO16 || msg.encoding == enc::TYPE_16UC1) {
    if (auto why = checkLayout(msg, 2); !why.empty()) return "labels: " + why;
    copyPixels<std::uint16_t>(msg, out, [](std::uint16_t l) { return l; });
    return {};
  }
  return "labels: encoding '" + msg.encoding + "' not supported (mono8, 8UC1, mono16 or 16UC1)";
}

std::string decodePriority(const sensor_msgs::Image& msg, int p_max, LabelImage& out) {
  if (msg.encoding != enc::MONO8 && msg.encoding != enc::TYPE_8UC1) {
    return "priority: encoding '" + msg.encoding +
           "' not supported (mono8 or 8UC1: per-pixel priority 0 = none, 1 .. p_max)";
  }
  if (auto why = checkLayout(msg, 1); !why.empty()) return "priority: " + why;
  std::size_t bad = 0;
  std::uint32_t bad_u = 0, bad_v = 0;
  int bad_value = 0;
  for (std::uint32_t v = 0; v < msg.height; ++v) {
    const std::uint8_t* row = msg.data.data() + static_cast<std::size_t>(v) * msg.step;
    for (std::uint32_t u = 0; u < msg.width; ++u) {
      if (row[u] <= p_max) continue;
      if (bad++ == 0) {
        bad_u = u;
        bad_v = v;
        bad_value = row[u];
      }
    }
  }
  if (bad > 0) {
    std::ostringstream why;
    why << "priority: " << bad << " pixel(s) outside [0, " << p_max << "] (first: " << bad_value
        << " at u = " << bad_u << ", v = " << bad_v
        << "); priorities are 0 (none) or 1 .. p_max = " << p_max;
    return why.str();
  }
  copyPixels<std::uint8_t>(msg, out, [](std::uint8_t p) { return std::uint16_t{p}; });
  return {};
}

sensor_msgs::Image encodePriority(const PriorityMask& priority, const std_msgs::Header& header) {
  return encodeRaw(priority, header, enc::MONO8);
}

sensor_msgs::Image encodeDepth(const DepthImage& depth, const std_msgs::Header& header) {
  return encodeRaw(depth, header, enc::TYPE_32FC1);
}

sensor_msgs::Image encodeLabels(const LabelImage& labels, const std_msgs::Header& header) {
  return encodeRaw(labels, header, enc::MONO16);
}

CameraIntrinsics CameraModel::image() const { return scaledCamera(full, stride); }

std::string decodeCameraInfo(const sensor_msgs::CameraInfo& msg, CameraModel& out) {
  std::ostringstream why;
  const auto& K = msg.K;
  if (!std::all_of(K.begin(), K.end(), [](double k) { return std::isfinite(k); }) || !(K[0] > 0) ||
      !(K[4] > 0)) {
    return "camera info: K must be finite with fx, fy > 0";
  }
  if (K[1] != 0 || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1) {
    return "camera info: K is not a pinhole matrix [fx 0 cx; 0 fy cy; 0 0 1]";
  }
  if (std::any_of(msg.D.begin(), msg.D.end(), [](double d) { return d != 0.0; })) {
    return "camera info: distortion coefficients are not zero; stem needs rectified images";
  }
  const int bx = msg.binning_x == 0 ? 1 : static_cast<int>(msg.binning_x);
  const int by = msg.binning_y == 0 ? 1 : static_cast<int>(msg.binning_y);
  if (bx != by || bx > 16) {
    why << "camera info: binning " << bx << " x " << by << " (must be equal and <= 16)";
    return why.str();
  }
  if (msg.width == 0 || msg.height == 0 || msg.width > kMaxImageSide ||
      msg.height > kMaxImageSide || static_cast<int>(msg.width) < bx ||
      static_cast<int>(msg.height) < by) {
    why << "camera info: size " << msg.width << " x " << msg.height << " is not usable";
    return why.str();
  }
  CameraModel model;
  model.full.fx = K[0];
  model.full.fy = K[4];
  model.full.cx = K[2];
  model.full.cy = K[5];
  model.full.width = static_cast<int>(msg.width);
  model.full.height = static_cast<int>(msg.height);
  model.stride = bx;
  out = model;
  return {};
}

sensor_msgs::CameraInfo encodeCameraInfo(const CameraIntrinsics& full, int stride,
                                         const std_msgs::Header& header) {
  sensor_msgs::CameraInfo msg;
  msg.header = header;
  msg.width = static_cast<std::uint32_t>(full.width);
  msg.height = static_cast<std::uint32_t>(full.height);
  msg.distortion_model = "plumb_bob";
  msg.D.assign(5, 0.0);
  msg.K = {full.fx, 0, full.cx, 0, full.fy, full.cy, 0, 0, 1};
  msg.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  msg.P = {full.fx, 0, full.cx, 0, 0, full.fy, full.cy, 0, 0, 0, 1, 0};
  msg.binning_x = msg.binning_y = static_cast<std::uint32_t>(std::max(1, stride));
  return msg;
}

geometry_msgs::Quaternion yawToQuaternion(double yaw_rad) {
  geometry_msgs::Quaternion q;
  q.w = std::cos(0.5 * yaw_rad);
  q.x = 0.0;
  q.y = 0.0;
  q.z = std::sin(0.5 * yaw_rad);
  return q;
}

double quaternionToYaw(const geometry_msgs::Quaternion& q) {
  if (q.x == 0.0 && q.y == 0.0) return wrapAngle(2.0 * std::atan2(q.z, q.w));
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

Transform bodyTransform(const geometry_msgs::Pose& pose) {
  const auto& q = pose.orientation;
  const Vec3 p_W(pose.position.x, pose.position.y, pose.position.z);
  if (q.x == 0.0 && q.y == 0.0) return Pose{p_W, quaternionToYaw(q)}.toTransform();
  Transform T_W_B = Transform::Identity();
  T_W_B.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
  T_W_B.translation() = p_W;
  return T_W_B;
}

std::string decodePose(const geometry_msgs::Pose& pose, const std::string& what, BodyState& out) {
  const auto& p = pose.position;
  const auto& q = pose.orientation;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
    return what + ": non-finite position";
  }
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w)) {
    return what + ": non-finite orientation";
  }
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (std::abs(norm - 1.0) > 1e-3) {
    std::ostringstream why;
    why << what << ": orientation quaternion has norm " << norm << " (must be 1 within 1e-3)";
    return why.str();
  }
  out.T_W_B = bodyTransform(pose);
  out.pose = Pose::fromTransform(out.T_W_B);
  if (q.x == 0.0 && q.y == 0.0) out.pose.yaw_rad = quaternionToYaw(q);
  return {};
}

std::string decodeOdometry(const nav_msgs::Odometry& msg, BodyState& out) {
  BodyState state;
  if (auto why = decodePose(msg.pose.pose, "odometry", state); !why.empty()) return why;
  if (!finite(msg.twist.twist.linear)) return "odometry: non-finite velocity";
  state.t_s = stampSeconds(msg.header.stamp);
  const auto& v = msg.twist.twist.linear;
  state.velocity_W = state.T_W_B.linear() * Vec3(v.x, v.y, v.z);
  out = state;
  return {};
}

nav_msgs::Odometry encodeOdometry(double t_s, const Pose& pose, const Vec3& velocity_W,
                                  const std::string& world_frame, const std::string& body_frame) {
  nav_msgs::Odometry msg;
  msg.header.stamp = toStamp(t_s);
  msg.header.frame_id = world_frame;
  msg.child_frame_id = body_frame;
  msg.pose.pose.position.x = pose.position_W.x();
  msg.pose.pose.position.y = pose.position_W.y();
  msg.pose.pose.position.z = pose.position_W.z();
  msg.pose.pose.orientation = yawToQuaternion(pose.yaw_rad);
  const Vec3 v_B = pose.toTransform().linear().transpose() * velocity_W;
  msg.twist.twist.linear.x = v_B.x();
  msg.twist.twist.linear.y = v_B.y();
  msg.twist.twist.linear.z = v_B.z();
  return msg;
}

trajectory_msgs::MultiDOFJointTrajectory encodeTrajectory(
    const std::vector<TrajectorySample>& samples, const std::string& world_frame) {
  trajectory_msgs::MultiDOFJointTrajectory msg;
  msg.header.frame_id = world_frame;
  msg.joint_names = {"base_link"};
  if (samples.empty()) return msg;
  msg.header.stamp = toStamp(samples.front().t_s);
  const auto t0_ns = static_cast<std::int64_t>(msg.header.stamp.toNSec());
  msg.points.reserve(samples.size());
  for (const auto& s : samples) {
    trajectory_msgs::MultiDOFJointTrajectoryPoint point;
    geometry_msgs::Transform transform;
    transform.translation.x = s.position_W.x();
    transform.translation.y = s.position_W.y();
    transform.translation.z = s.position_W.z();
    transform.rotation = yawToQuaternion(s.yaw_rad);
    geometry_msgs::Twist twist;
    twist.linear.x = s.velocity_W.x();
    twist.linear.y = s.velocity_W.y();
    twist.linear.z = s.velocity_W.z();
    twist.angular.z = s.yaw_rate_rad_s;
    point.transforms.push_back(transform);
    point.velocities.push_back(twist);
    const auto t_ns = static_cast<std::int64_t>(toStamp(s.t_s).toNSec());
    point.time_from_start.fromNSec(t_ns - t0_ns);
    msg.points.push_back(std::move(point));
  }
  return msg;
}

std::string decodeTrajectory(const trajectory_msgs::MultiDOFJointTrajectory& msg,
                             std::vector<TrajectorySample>& out) {
  if (msg.points.empty()) return "trajectory: no points";
  std::vector<TrajectorySample> samples;
  samples.reserve(msg.points.size());
  const auto t0_ns = static_cast<std::int64_t>(msg.header.stamp.toNSec());
  for (const auto& point : msg.points) {
    if (point.transforms.empty()) return "trajectory: a point without a transform";
    const auto& tr = point.transforms.front();
    TrajectorySample s;
    const std::int64_t t_ns = t0_ns + point.time_from_start.toNSec();
    if (t_ns < 0) return "trajectory: a point before time 0 (stamp + time_from_start < 0)";
    s.t_s = static_cast<double>(t_ns) / 1e9;
    s.position_W = Vec3(tr.translation.x, tr.translation.y, tr.translation.z);
    s.yaw_rad = quaternionToYaw(tr.rotation);
    if (!point.velocities.empty()) {
      const auto& tw = point.velocities.front();
      s.velocity_W = Vec3(tw.linear.x, tw.linear.y, tw.linear.z);
      s.yaw_rate_rad_s = tw.angular.z;
    }
    if (!s.position_W.allFinite() || !s.velocity_W.allFinite() || !std::isfinite(s.yaw_rad) ||
        !std::isfinite(s.yaw_rate_rad_s) || !std::isfinite(s.t_s)) {
      return "trajectory: non-finite point";
    }
    if (!samples.empty() && !(s.t_s > samples.back().t_s)) {
      // Points closer than the nanosecond resolution of the message (the planner splices plans
      // at sub-nanosecond offsets) collapse onto one time: keep the first.
      if (samples.back().t_s - s.t_s < 1e-6) continue;
      return "trajectory: point times are decreasing";
    }
    samples.push_back(s);
  }
  out = std::move(samples);
  return {};
}

geometry_msgs::PoseStamped encodeSetpoint(const TrajectorySample& sample, double t_s,
                                          const std::string& world_frame) {
  geometry_msgs::PoseStamped msg;
  msg.header.stamp = toStamp(t_s);
  msg.header.frame_id = world_frame;
  msg.pose.position.x = sample.position_W.x();
  msg.pose.position.y = sample.position_W.y();
  msg.pose.position.z = sample.position_W.z();
  msg.pose.orientation = yawToQuaternion(sample.yaw_rad);
  return msg;
}

}  // namespace stem::ros1
