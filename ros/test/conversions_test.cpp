// Message conversion without a roscore: encodings, layouts and round trips.

#include "conversions.h"

#include <gtest/gtest.h>
#include <sensor_msgs/image_encodings.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "stem/core/scaled_camera.h"

namespace stem::ros1 {
namespace {

namespace enc = sensor_msgs::image_encodings;

template <typename T>
sensor_msgs::Image rawImage(int w, int h, const std::string& encoding, std::vector<T> pixels,
                            int pad_bytes = 0) {
  sensor_msgs::Image msg;
  msg.width = static_cast<std::uint32_t>(w);
  msg.height = static_cast<std::uint32_t>(h);
  msg.encoding = encoding;
  msg.step = static_cast<std::uint32_t>(w * sizeof(T) + pad_bytes);
  msg.data.assign(static_cast<std::size_t>(msg.step) * h, 0xAB);
  for (int v = 0; v < h; ++v)
    std::memcpy(msg.data.data() + v * msg.step, pixels.data() + v * w, w * sizeof(T));
  return msg;
}

TEST(DecodeDepth, Mono16MillimetresWithRowPadding) {
  const auto msg =
      rawImage<std::uint16_t>(3, 2, enc::TYPE_16UC1, {0, 1000, 2500, 1, 65535, 300}, 2);
  DepthImage depth;
  ASSERT_EQ(decodeDepth(msg, depth), "");
  ASSERT_TRUE(depth.sameShape(3, 2));
  EXPECT_FLOAT_EQ(depth.at(0, 0), 0.0f);  // 0 mm = no return
  EXPECT_FLOAT_EQ(depth.at(1, 0), 1.0f);
  EXPECT_FLOAT_EQ(depth.at(2, 0), 2.5f);
  EXPECT_FLOAT_EQ(depth.at(0, 1), 0.001f);
  EXPECT_FLOAT_EQ(depth.at(1, 1), 65.535f);
  EXPECT_FLOAT_EQ(depth.at(2, 1), 0.3f);
}

TEST(DecodeDepth, Float32MetresBitExactRoundTrip) {
  DepthImage in(4, 3, 1.25f);
  in.at(1, 2) = std::numeric_limits<float>::quiet_NaN();
  in.at(3, 0) = 0.1f;
  DepthImage out;
  ASSERT_EQ(decodeDepth(encodeDepth(in, std_msgs::Header{}), out), "");
  ASSERT_TRUE(out.sameShape(in));
  EXPECT_EQ(std::memcmp(in.data(), out.data(), in.size() * sizeof(float)), 0);
}

TEST(DecodeDepth, RejectsWrongEncodingAndBrokenLayouts) {
  DepthImage depth;
  auto rgb = rawImage<std::uint8_t>(2, 2, enc::RGB8, {1, 2, 3, 4});
  EXPECT_NE(decodeDepth(rgb, depth).find("encoding 'rgb8' not supported"), std::string::npos);
  auto shortData = rawImage<float>(2, 2, enc::TYPE_32FC1, {1, 2, 3, 4});
  shortData.data.resize(10);
  EXPECT_NE(decodeDepth(shortData, depth).find("image data has 10 B"), std::string::npos);
  auto badStep = rawImage<float>(2, 2, enc::TYPE_32FC1, {1, 2, 3, 4});
  badStep.step = 4;
  EXPECT_NE(decodeDepth(badStep, depth).find("row step"), std::string::npos);
  auto big = rawImage<float>(2, 2, enc::TYPE_32FC1, {1, 2, 3, 4});
  big.is_bigendian = 1;
  EXPECT_NE(decodeDepth(big, depth).find("big-endian"), std::string::npos);
  auto empty = rawImage<float>(0, 0, enc::TYPE_32FC1, {});
  EXPECT_NE(decodeDepth(empty, depth).find("image size 0 x 0"), std::string::npos);
}

TEST(DecodeLabels, Mono8AndMono16) {
  LabelImage labels;
  ASSERT_EQ(decodeLabels(rawImage<std::uint8_t>(2, 1, enc::MONO8, {0, 7}, 3), labels), "");
  EXPECT_EQ(labels.at(0, 0), 0);
  EXPECT_EQ(labels.at(1, 0), 7);
  LabelImage in(3, 2, 0);
  in.at(2, 1) = 300;
  ASSERT_EQ(decodeLabels(encodeLabels(in, std_msgs::Header{}), labels), "");
  EXPECT_EQ(labels.pixels(), in.pixels());
  EXPECT_NE(decodeLabels(rawImage<float>(1, 1, enc::TYPE_32FC1, {1.f}), labels).find("32FC1"),
            std::string::npos);
}

TEST(CameraInfo, RoundTripWithBinningMatchesTheSimulatorScaling) {
  CameraIntrinsics full;  // D455 848 x 480
  const auto msg = encodeCameraInfo(full, 4, std_msgs::Header{});
  CameraModel model;
  ASSERT_EQ(decodeCameraInfo(msg, model), "");
  EXPECT_EQ(model.stride, 4);
  const CameraIntrinsics a = model.image(), b = scaledCamera(full, 4);
  EXPECT_EQ(a.width, 212);
  EXPECT_EQ(a.height, 120);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
}

TEST(CameraInfo, RejectsDistortionBadKAndUnequalBinning) {
  CameraModel model;
  auto msg = encodeCameraInfo(CameraIntrinsics{}, 1, std_msgs::Header{});
  msg.D[0] = 0.1;
  EXPECT_NE(decodeCameraInfo(msg, model).find("distortion"), std::string::npos);
  msg = encodeCameraInfo(CameraIntrinsics{}, 1, std_msgs::Header{});
  msg.K[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(decodeCameraInfo(msg, model).find("K must be finite"), std::string::npos);
  msg = encodeCameraInfo(CameraIntrinsics{}, 2, std_msgs::Header{});
  msg.binning_y = 1;
  EXPECT_NE(decodeCameraInfo(msg, model).find("binning 2 x 1"), std::string::npos);
}

TEST(Odometry, RoundTripKeepsPoseAndWorldVelocity) {
  const Pose pose{Vec3(1.5, -2.0, 0.8), 2.7};
  const Vec3 v_W(0.3, -0.1, 0.05);
  BodyState state;
  ASSERT_EQ(decodeOdometry(encodeOdometry(12.3, pose, v_W, "world", "base_link"), state), "");
  EXPECT_NEAR(state.t_s, 12.3, 1e-9);
  EXPECT_EQ(state.pose.position_W, pose.position_W);
  EXPECT_NEAR(state.pose.yaw_rad, pose.yaw_rad, 1e-14);
  EXPECT_LT((state.velocity_W - v_W).norm(), 1e-14);
  EXPECT_TRUE(state.T_W_B.isApprox(pose.toTransform(), 1e-14));
}

TEST(Odometry, KeepsRollAndPitchInTheTransform) {
  nav_msgs::Odometry msg;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Vec3::UnitZ()) *
                             Eigen::AngleAxisd(0.1, Vec3::UnitY()));
  msg.pose.pose.orientation.w = q.w();
  msg.pose.pose.orientation.x = q.x();
  msg.pose.pose.orientation.y = q.y();
  msg.pose.pose.orientation.z = q.z();
  BodyState state;
  ASSERT_EQ(decodeOdometry(msg, state), "");
  EXPECT_TRUE(state.T_W_B.linear().isApprox(q.toRotationMatrix(), 1e-12));
  EXPECT_NEAR(state.pose.yaw_rad, 0.4, 1e-12);
}

TEST(Odometry, RejectsNaNAndNonUnitQuaternions) {
  BodyState state;
  auto msg = encodeOdometry(1.0, Pose{}, Vec3::Zero(), "world", "base_link");
  msg.pose.pose.position.y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(decodeOdometry(msg, state), "odometry: non-finite position");
  msg = encodeOdometry(1.0, Pose{}, Vec3::Zero(), "world", "base_link");
  msg.pose.pose.orientation.w = std::numeric_limits<double>::infinity();
  EXPECT_EQ(decodeOdometry(msg, state), "odometry: non-finite orientation");
  msg = encodeOdometry(1.0, Pose{}, Vec3::Zero(), "world", "base_link");
  msg.pose.pose.orientation.w = 0.0;  // all-zero quaternion (a common uninitialised message)
  EXPECT_NE(decodeOdometry(msg, state).find("norm 0"), std::string::npos);
  msg = encodeOdometry(1.0, Pose{}, Vec3::Zero(), "world", "base_link");
  msg.twist.twist.linear.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(decodeOdometry(msg, state), "odometry: non-finite velocity");
}

TEST(Trajectory, RoundTripWithinNanosecondsAndUlps) {
  std::vector<TrajectorySample> in;
  for (int k = 0; k < 50; ++k) {
    TrajectorySample s;
    s.t_s = 3.1 + 0.05 * k;
    s.position_W = Vec3(0.1 * k, -0.02 * k, 1.0);
    s.velocity_W = Vec3(0.5, -0.1, 0.0);
    s.yaw_rad = -3.0 + 0.12 * k;
    s.yaw_rate_rad_s = 0.12 / 0.05;
    in.push_back(s);
  }
  std::vector<TrajectorySample> out;
  ASSERT_EQ(decodeTrajectory(encodeTrajectory(in, "world"), out), "");
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_NEAR(out[i].t_s, in[i].t_s, 2e-9);
    EXPECT_EQ(out[i].position_W, in[i].position_W);
    EXPECT_EQ(out[i].velocity_W, in[i].velocity_W);
    EXPECT_NEAR(std::remainder(out[i].yaw_rad - in[i].yaw_rad, 2 * kPi), 0.0, 1e-14);
    EXPECT_EQ(out[i].yaw_rate_rad_s, in[i].yaw_rate_rad_s);
  }
}

TEST(Trajectory, RejectsEmptyAndDecreasingTimes) {
  std::vector<TrajectorySample> out;
  EXPECT_EQ(decodeTrajectory(encodeTrajectory({}, "world"), out), "trajectory: no points");
  std::vector<TrajectorySample> in(2);
  in[0].t_s = 1.0;
  in[1].t_s = 0.5;
  EXPECT_EQ(decodeTrajectory(encodeTrajectory(in, "world"), out),
            "trajectory: point times are decreasing");
}

TEST(Trajectory, PointsWithinOneNanosecondCollapse) {
  // The planner splices plans at sub-nanosecond offsets; the message's nanosecond times make
  // such points equal. The first is kept, the trajectory stays usable.
  std::vector<TrajectorySample> in(3);
  in[0].t_s = 2.0;
  in[1].t_s = 2.0 + 1e-12;
  in[1].position_W = Vec3(5, 5, 5);
  in[2].t_s = 2.05;
  std::vector<TrajectorySample> out;
  ASSERT_EQ(decodeTrajectory(encodeTrajectory(in, "world"), out), "");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].position_W, Vec3::Zero());
  EXPECT_NEAR(out[1].t_s, 2.05, 1e-9);
}

TEST(Stamps, NanosecondTimesRoundTripExactly) {
  // A time that is the nearest double of a nanosecond value survives toStamp + stampSeconds bit
  // for bit; ros::Time::toSec (sec + nsec * 1e-9) does not always give that double back.
  int to_sec_differs = 0;
  for (std::int64_t ms = 0; ms < 20000; ms += 7) {
    const std::int64_t ns = ms * 1000000 + ms % 13;
    const double t = static_cast<double>(ns) / 1e9;
    const ros::Time stamp = toStamp(t);
    ASSERT_EQ(static_cast<std::int64_t>(stamp.toNSec()), ns) << t;
    ASSERT_EQ(stampSeconds(stamp), t) << ns;
    to_sec_differs += stamp.toSec() != t;
  }
  EXPECT_GT(to_sec_differs, 0);  // the reason stampSeconds exists
  EXPECT_EQ(toStamp(-1.0).toNSec(), 0u);
  EXPECT_EQ(toStamp(std::numeric_limits<double>::quiet_NaN()).toNSec(), 0u);
  EXPECT_EQ(toStamp(0.3).toNSec(), 300000000u);
}

TEST(Trajectory, NanosecondSampleTimesRoundTripExactly) {
  std::vector<TrajectorySample> in;
  for (int k = 0; k < 200; ++k) {
    TrajectorySample s;
    s.t_s =
        static_cast<double>(std::int64_t{1400000000} + std::int64_t{10000000} * k + k % 3) / 1e9;
    s.position_W = Vec3(0.1 * k, 0, 1);
    in.push_back(s);
  }
  std::vector<TrajectorySample> out;
  ASSERT_EQ(decodeTrajectory(encodeTrajectory(in, "world"), out), "");
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) EXPECT_EQ(out[i].t_s, in[i].t_s) << i;
}

TEST(Trajectory, RejectsPointsBeforeTimeZero) {
  std::vector<TrajectorySample> in(2);
  in[0].t_s = 0.5;
  in[1].t_s = 0.6;
  auto msg = encodeTrajectory(in, "world");
  msg.points[0].time_from_start = ros::Duration(-1.0);
  std::vector<TrajectorySample> out;
  EXPECT_NE(decodeTrajectory(msg, out).find("before time 0"), std::string::npos);
}

TEST(DecodePriority, Mono8And8UC1InTheCoresScale) {
  for (const char* encoding : {"mono8", "8UC1"}) {
    const auto msg = rawImage<std::uint8_t>(3, 2, encoding, {0, 1, 8, 4, 0, 7}, 1);
    LabelImage priority;
    ASSERT_EQ(decodePriority(msg, 8, priority), "") << encoding;
    ASSERT_TRUE(priority.sameShape(3, 2));
    EXPECT_EQ(priority.at(0, 0), 0);
    EXPECT_EQ(priority.at(2, 0), 8);
    EXPECT_EQ(priority.at(0, 1), 4);
    EXPECT_EQ(priority.at(2, 1), 7);
  }
  const PriorityMask mask(2, 2, 5);
  LabelImage back;
  ASSERT_EQ(decodePriority(encodePriority(mask, {}), 8, back), "");
  EXPECT_EQ(back.at(1, 1), 5);
}

TEST(DecodePriority, RejectsValuesAbovePMaxAndOtherEncodings) {
  LabelImage priority;
  const auto msg = rawImage<std::uint8_t>(3, 2, "mono8", {0, 1, 8, 9, 0, 200});
  const std::string why = decodePriority(msg, 8, priority);
  EXPECT_NE(why.find("2 pixel(s) outside [0, 8]"), std::string::npos) << why;
  EXPECT_NE(why.find("first: 9 at u = 0, v = 1"), std::string::npos) << why;
  EXPECT_EQ(decodePriority(msg, 255, priority), "");  // the same image is valid for p_max 255
  const auto wide = rawImage<std::uint16_t>(2, 1, "mono16", {1, 2});
  EXPECT_NE(decodePriority(wide, 8, priority).find("encoding 'mono16' not supported"),
            std::string::npos);
  auto short_data = rawImage<std::uint8_t>(2, 2, "mono8", {1, 2, 3, 4});
  short_data.data.resize(3);
  EXPECT_NE(decodePriority(short_data, 8, priority).find("priority: image data has 3 B"),
            std::string::npos);
}

}  // namespace
}  // namespace stem::ros1
