// Body poses from TF without a roscore: tf2::BufferCore filled by hand, looked up at image stamps.

#include "tf_pose_source.h"

#include <gtest/gtest.h>

#include <limits>

#include "frame_assembler.h"

namespace stem::ros1 {
namespace {

geometry_msgs::TransformStamped transformAt(double t_s, const Pose& pose,
                                            const std::string& parent = "world",
                                            const std::string& child = "base_link") {
  geometry_msgs::TransformStamped T;
  T.header.stamp = toStamp(t_s);
  T.header.frame_id = parent;
  T.child_frame_id = child;
  T.transform.translation.x = pose.position_W.x();
  T.transform.translation.y = pose.position_W.y();
  T.transform.translation.z = pose.position_W.z();
  T.transform.rotation = yawToQuaternion(pose.yaw_rad);
  return T;
}

/// The body flies along x at 2 m/s, turning at 0.5 rad/s.
Pose flight(double t_s) { return Pose{Vec3(2.0 * t_s, 1.0, 1.5), 0.5 * t_s}; }

struct TfFixture : ::testing::Test {
  tf2::BufferCore buffer;
  TfPoseSource source{buffer, TfPoseConfig{}};
  void publish(double t_s) {
    ASSERT_TRUE(buffer.setTransform(transformAt(t_s, flight(t_s)), "test"));
  }
};

TEST_F(TfFixture, PoseAtTheStampAndVelocityFromTheLastTwoSamples) {
  for (int k = 0; k <= 3; ++k) publish(0.1 * k);
  const PoseLookup at = source.at(0.2, false);
  ASSERT_EQ(at.status, PoseLookup::Status::kFound) << at.reason;
  EXPECT_EQ(at.body.t_s, 0.2);
  EXPECT_EQ(at.body.pose.position_W, flight(0.2).position_W);  // a sample time: no interpolation
  EXPECT_NEAR(at.body.pose.yaw_rad, 0.1, 1e-15);
  EXPECT_TRUE(at.body.T_W_B.isApprox(flight(0.2).toTransform(), 1e-14));
  // (p(0.2) - p(0.19)) / 0.01 with p(0.19) interpolated between the samples 0.1 and 0.2.
  EXPECT_NEAR((at.body.velocity_W - Vec3(2.0, 0, 0)).norm(), 0.0, 1e-9);
  // Between samples: interpolated pose.
  const PoseLookup mid = source.at(0.25, false);
  ASSERT_EQ(mid.status, PoseLookup::Status::kFound);
  EXPECT_NEAR((mid.body.pose.position_W - flight(0.25).position_W).norm(), 0.0, 1e-12);
}

TEST_F(TfFixture, ZeroVelocityWithoutHistory) {
  publish(0.0);
  publish(0.1);
  const PoseLookup first = source.at(0.0, false);
  ASSERT_EQ(first.status, PoseLookup::Status::kFound) << first.reason;
  EXPECT_EQ(first.body.velocity_W, Vec3::Zero());
}

TEST_F(TfFixture, WaitsForTfToReachTheStampThenDropsStale) {
  publish(0.0);
  publish(0.1);
  EXPECT_EQ(source.at(0.2, false).status, PoseLookup::Status::kWait);
  EXPECT_EQ(source.at(0.2, true).status, PoseLookup::Status::kWait);  // TF may lag the images
  const PoseLookup stale = source.at(0.7, false);                     // 0.6 s > max_age_s 0.5
  ASSERT_EQ(stale.status, PoseLookup::Status::kDrop);
  EXPECT_EQ(stale.kind, "stale-tf");
  EXPECT_NE(stale.reason.find("newest transform is at 0.1 s"), std::string::npos) << stale.reason;
  publish(0.2);
  EXPECT_EQ(source.at(0.2, false).status, PoseLookup::Status::kFound);
}

TEST_F(TfFixture, NoTransformWaitsUntilANewerFrameIsComplete) {
  EXPECT_EQ(source.at(1.0, false).status, PoseLookup::Status::kWait);
  const PoseLookup none = source.at(1.0, true);
  ASSERT_EQ(none.status, PoseLookup::Status::kDrop);
  EXPECT_EQ(none.kind, "no-tf");
  EXPECT_NE(none.reason.find("TF world <- base_link"), std::string::npos) << none.reason;
  // Another tree does not help.
  ASSERT_TRUE(buffer.setTransform(transformAt(1.0, flight(1.0), "map", "drone"), "test"));
  EXPECT_EQ(source.at(1.0, true).kind, "no-tf");
}

TEST_F(TfFixture, StampOlderThanTheBufferIsDropped) {
  publish(20.0);
  publish(20.1);
  const PoseLookup old = source.at(5.0, false);  // extrapolation into the past
  ASSERT_EQ(old.status, PoseLookup::Status::kDrop);
  EXPECT_EQ(old.kind, "tf-lookup");
  EXPECT_NE(old.reason.find("at 5 s"), std::string::npos) << old.reason;
}

TEST_F(TfFixture, ChainsThroughIntermediateFrames) {
  tf2::BufferCore chain;
  geometry_msgs::TransformStamped odom =
      transformAt(0.0, Pose{Vec3(10, 0, 0), 0.0}, "world", "odom");
  ASSERT_TRUE(chain.setTransform(odom, "test", true));  // static
  ASSERT_TRUE(chain.setTransform(transformAt(1.0, flight(1.0), "odom", "base_link"), "test"));
  TfPoseSource through(chain, TfPoseConfig{});
  const PoseLookup at = through.at(1.0, false);
  ASSERT_EQ(at.status, PoseLookup::Status::kFound) << at.reason;
  EXPECT_NEAR((at.body.pose.position_W - (flight(1.0).position_W + Vec3(10, 0, 0))).norm(), 0,
              1e-12);
}

TEST(CheckTransform, RejectsNaNNonUnitAndUnnamed) {
  auto T = transformAt(1.0, flight(1.0));
  EXPECT_EQ(checkTransform(T), "");
  T.transform.translation.y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(checkTransform(T), "tf world -> base_link: non-finite position");
  T = transformAt(1.0, flight(1.0));
  T.transform.rotation.w = std::numeric_limits<double>::infinity();
  EXPECT_EQ(checkTransform(T), "tf world -> base_link: non-finite orientation");
  T = transformAt(1.0, flight(1.0));
  T.transform.rotation.w = 0.0;
  T.transform.rotation.z = 0.0;
  EXPECT_NE(checkTransform(T).find("norm 0"), std::string::npos);
  T = transformAt(1.0, flight(1.0));
  T.child_frame_id.clear();
  EXPECT_EQ(checkTransform(T), "tf: empty frame_id or child_frame_id");
}

TEST(TfPoseConfig, ValidateNamesTheField) {
  TfPoseConfig config;
  config.velocity_dt_s = 0;
  EXPECT_THROW(config.validate(), std::exception);
  config = TfPoseConfig{};
  config.body_frame = config.world_frame;
  EXPECT_THROW(config.validate(), std::exception);
}

TEST(FrameAssemblerOverTf, ImagesWaitForTheirTransform) {
  tf2::BufferCore buffer;
  TfPoseSource source(buffer, TfPoseConfig{});
  FrameAssembler assembler(AssemblerConfig{}, &source);
  CameraModel camera;
  camera.full.width = 4;
  camera.full.height = 3;
  camera.full.fx = camera.full.fy = 2.0;
  camera.full.cx = 2.0;
  camera.full.cy = 1.5;
  assembler.setCamera(camera);
  assembler.addOdometry(BodyState{});  // ignored: the poses come from TF
  ASSERT_TRUE(buffer.setTransform(transformAt(0.9, flight(0.9)), "test"));
  assembler.addDepth(1.0, DepthImage(4, 3, 1.0f));
  assembler.addLabels(1.0, LabelImage(4, 3, 1));
  auto out = assembler.poll();
  EXPECT_TRUE(out.frames.empty());  // TF has not reached the stamp yet
  EXPECT_TRUE(out.dropped.empty());
  ASSERT_TRUE(buffer.setTransform(transformAt(1.0, flight(1.0)), "test"));
  out = assembler.poll();
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_EQ(out.frames[0].body.pose.position_W, flight(1.0).position_W);
  EXPECT_NEAR((out.frames[0].body.velocity_W - Vec3(2, 0, 0)).norm(), 0, 1e-9);
  // A stamp more than max_age_s ahead of the newest transform is dropped with the reason.
  assembler.addDepth(2.0, DepthImage(4, 3, 1.0f));
  assembler.addLabels(2.0, LabelImage(4, 3, 1));
  out = assembler.poll();
  ASSERT_EQ(out.dropped.size(), 1u);
  EXPECT_EQ(out.dropped[0].kind, "stale-tf");
}

}  // namespace
}  // namespace stem::ros1
