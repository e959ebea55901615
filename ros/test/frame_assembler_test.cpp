// Frame pairing without a roscore: every image stamp ends as one frame or one drop with a reason.

#include "frame_assembler.h"

#include <gtest/gtest.h>

namespace stem::ros1 {
namespace {

CameraModel smallCamera() {
  CameraModel model;
  model.full.width = 8;
  model.full.height = 6;
  model.full.fx = model.full.fy = 4.0;
  model.full.cx = 4.0;
  model.full.cy = 3.0;
  model.stride = 2;  // images arrive at 4 x 3
  return model;
}

BodyState odometryAt(double t_s) {
  BodyState state;
  state.t_s = t_s;
  state.pose.position_W = Vec3(t_s, 0, 1);
  state.T_W_B = state.pose.toTransform();
  return state;
}

struct Fixture : ::testing::Test {
  FrameAssembler assembler;
  void images(double t_s, int w = 4, int h = 3, int lw = 4, int lh = 3) {
    assembler.addDepth(t_s, DepthImage(w, h, 1.0f));
    assembler.addLabels(t_s, LabelImage(lw, lh, 1));
  }
};

TEST_F(Fixture, PairsImagesWithTheNearestOdometryInAnyArrivalOrder) {
  assembler.setCamera(smallCamera());
  assembler.addOdometry(odometryAt(0.95));
  assembler.addLabels(1.0, LabelImage(4, 3, 2));
  EXPECT_TRUE(assembler.poll().frames.empty());  // depth still missing
  assembler.addDepth(1.0, DepthImage(4, 3, 1.0f));
  EXPECT_TRUE(assembler.poll().frames.empty());  // odometry 50 ms off: a closer one may come
  assembler.addOdometry(odometryAt(1.0));
  const auto out = assembler.poll();
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_TRUE(out.dropped.empty());
  EXPECT_EQ(out.frames[0].t_s, 1.0);
  EXPECT_EQ(out.frames[0].body.t_s, 1.0);
  EXPECT_EQ(out.frames[0].camera.width, 4);
  EXPECT_EQ(out.frames[0].stride, 2);
  EXPECT_EQ(out.frames[0].labels.at(0, 0), 2);
}

TEST_F(Fixture, DropsWithoutCameraInfo) {
  assembler.addOdometry(odometryAt(1.0));
  images(1.0);
  const auto out = assembler.poll();
  ASSERT_EQ(out.dropped.size(), 1u);
  EXPECT_EQ(out.dropped[0].kind, "no-camera-info");
  EXPECT_TRUE(out.frames.empty());
}

TEST_F(Fixture, DropsMismatchedSizes) {
  assembler.setCamera(smallCamera());
  assembler.addOdometry(odometryAt(1.0));
  assembler.addOdometry(odometryAt(2.0));
  images(1.0, 8, 6, 8, 6);  // full size although the camera info says binning 2
  images(2.0, 4, 3, 3, 3);
  const auto out = assembler.poll();
  ASSERT_EQ(out.dropped.size(), 2u);
  EXPECT_EQ(out.dropped[0].kind, "size-mismatch-depth");
  EXPECT_NE(out.dropped[0].reason.find("8 x 6 but the camera info gives 4 x 3"), std::string::npos);
  EXPECT_EQ(out.dropped[1].kind, "size-mismatch-labels");
}

TEST_F(Fixture, DropsStaleOdometry) {
  assembler.setCamera(smallCamera());
  assembler.addOdometry(odometryAt(1.0));
  images(5.0);  // newest odometry 4 s older than the image
  auto out = assembler.poll();
  ASSERT_EQ(out.dropped.size(), 1u);
  EXPECT_EQ(out.dropped[0].kind, "stale-odometry");
  // Odometry that passed the image without one within the offset: stale too.
  assembler.addOdometry(odometryAt(5.95));
  assembler.addOdometry(odometryAt(6.2));
  images(6.1);
  out = assembler.poll();
  ASSERT_EQ(out.dropped.size(), 1u);
  EXPECT_EQ(out.dropped[0].kind, "stale-odometry");
}

TEST_F(Fixture, BadImageDropsItsStampAndDiscardsThePartner) {
  assembler.setCamera(smallCamera());
  assembler.addOdometry(odometryAt(1.0));
  assembler.addBadImage(1.0, "bad-depth", "depth: encoding 'rgb8' not supported");
  assembler.addLabels(1.0, LabelImage(4, 3, 1));  // arrives later, silently discarded
  auto out = assembler.poll();
  ASSERT_EQ(out.dropped.size(), 1u);
  EXPECT_EQ(out.dropped[0].kind, "bad-depth");
  EXPECT_TRUE(out.frames.empty());
  out = assembler.poll();
  EXPECT_TRUE(out.dropped.empty());
  EXPECT_TRUE(out.frames.empty());
}

TEST_F(Fixture, AnIncompletePairIsDroppedOnceANewerOneIsComplete) {
  assembler.setCamera(smallCamera());
  assembler.addOdometry(odometryAt(1.0));
  assembler.addOdometry(odometryAt(1.1));
  assembler.addDepth(1.0, DepthImage(4, 3, 1.0f));  // its label image never comes
  images(1.1);
  const auto out = assembler.poll();
  ASSERT_EQ(out.dropped.size(), 1u);
  EXPECT_EQ(out.dropped[0].kind, "missing-labels");
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_EQ(out.frames[0].t_s, 1.1);
}

TEST_F(Fixture, NoOdometryAtAllDropsWhenTheNextFrameIsComplete) {
  assembler.setCamera(smallCamera());
  images(1.0);
  EXPECT_TRUE(assembler.poll().dropped.empty());
  images(1.1);
  const auto out = assembler.poll();
  ASSERT_EQ(out.dropped.size(), 1u);
  EXPECT_EQ(out.dropped[0].kind, "no-odometry");
}

TEST(OnceFilter, FirstTimeOnly) {
  OnceFilter once;
  EXPECT_TRUE(once.first("bad-depth"));
  EXPECT_FALSE(once.first("bad-depth"));
  EXPECT_TRUE(once.first("stale-odometry"));
}

}  // namespace
}  // namespace stem::ros1
