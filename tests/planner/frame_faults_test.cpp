// Bad sensor input on the SearchPlanner itself (issue 14): NaN / inf depth, an empty frame, a frame
// out of order, a pose jump and a missing label image are skipped with a reason, never thrown,
// never integrated into the maps, and the planner keeps planning on the next good frame.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "planner_test_util.h"
#include "stem/planner/planner_config.h"
#include "stem/planner/search_planner.h"

namespace stem::planner {
namespace {

using test::kBox;
using test::kMap;
using test::mount;
using test::smallCamera;

/// A frame of a wall at `depth_m` (labels `label`) seen from `position` looking along +x.
struct Frame {
  DepthImage depth;
  LabelImage labels;
  SensorFrame frame;
  Frame(float depth_m, std::uint16_t label, double t_s, Vec3 position = Vec3(0, 0, 1))
      : depth(smallCamera().width, smallCamera().height, depth_m),
        labels(smallCamera().width, smallCamera().height, label) {
    frame.t_s = t_s;
    frame.depth = &depth;
    frame.labels = &labels;
    setPosition(position);
  }
  void setPosition(const Vec3& p) {
    frame.body = Pose{p, 0.0};
    frame.T_W_C = Transform(Eigen::Translation3d(p)) * mount();
  }
};

class FrameFaults : public ::testing::Test {
 protected:
  FrameFaults() {
    PlannerConfig config = loadMethod("stem");
    config.map.pixel_skip = 1;
    config.map.border_margin_px = 0;
    planner_ = std::make_unique<SearchPlanner>(config, kMap, kBox, smallCamera(), mount(),
                                               semantics::PriorityTable::earthquake(), 1);
    blood_ = semantics::PriorityTable::earthquake().labels().value("blood").value();
  }
  double known() const { return planner_->occupancy().knownVolumeM3(); }
  /// A good frame at t_s (a labelled wall at 2.5 m) must be integrated and lead to a plan.
  void expectRecovers(double t_s, const Vec3& position = Vec3(0, 0, 1)) {
    Frame good(2.5f, blood_, t_s, position);
    const FrameResult r = planner_->processFrame(good.frame);
    EXPECT_EQ(r.status, FrameStatus::kIntegrated) << r.message;
    EXPECT_FALSE(planner_->planningRecords().empty());
    EXPECT_FALSE(planner_->trajectory().empty()) << "the planner must keep commanding a trajectory";
  }
  std::unique_ptr<SearchPlanner> planner_;
  std::uint16_t blood_ = 0;
};

TEST_F(FrameFaults, NanAndInfiniteDepthNeverCorruptTheMap) {
  Frame nan_frame(std::numeric_limits<float>::quiet_NaN(), blood_, 0.0);
  FrameResult r;
  EXPECT_NO_THROW(r = planner_->processFrame(nan_frame.frame));
  EXPECT_EQ(r.status, FrameStatus::kIntegrated);
  EXPECT_EQ(known(), 0.0) << "NaN pixels must be skipped, not integrated";
  EXPECT_EQ(planner_->priorities().numObserved(), 0) << "no 4D point from a NaN depth";
  Frame minus_inf(-std::numeric_limits<float>::infinity(), blood_, 0.1);
  EXPECT_NO_THROW(planner_->processFrame(minus_inf.frame));
  EXPECT_EQ(known(), 0.0);
  // Half NaN, half a wall at 2 m: only the valid half is integrated, exactly as without the NaNs.
  Frame mixed(2.0f, blood_, 0.2);
  Frame reference(2.0f, blood_, 0.2);
  for (int v = 0; v < mixed.depth.height(); ++v) {
    for (int u = 0; u < mixed.depth.width() / 2; ++u) {
      mixed.depth.at(u, v) = std::numeric_limits<float>::quiet_NaN();
      reference.depth.at(u, v) = 0.0f;  // skipped (too close / invalid)
    }
  }
  PlannerConfig config = loadMethod("stem");
  config.map.pixel_skip = 1;
  config.map.border_margin_px = 0;
  SearchPlanner other(config, kMap, kBox, smallCamera(), mount(),
                      semantics::PriorityTable::earthquake(), 1);
  EXPECT_NO_THROW(planner_->processFrame(mixed.frame));
  other.processFrame(reference.frame);
  EXPECT_GT(known(), 0.0);
  EXPECT_EQ(known(), other.occupancy().knownVolumeM3());
  EXPECT_EQ(planner_->occupancy().explorationCounts().occupied,
            other.occupancy().explorationCounts().occupied);
  expectRecovers(0.3);
}

TEST_F(FrameFaults, EmptyFrameIsRejected) {
  DepthImage empty_depth;
  LabelImage empty_labels;
  SensorFrame frame;
  frame.t_s = 0.0;
  frame.depth = &empty_depth;
  frame.labels = &empty_labels;
  FrameResult r;
  EXPECT_NO_THROW(r = planner_->processFrame(frame));
  EXPECT_EQ(r.status, FrameStatus::kRejected);
  EXPECT_NE(r.message.find("no depth image"), std::string::npos) << r.message;
  frame.depth = nullptr;
  frame.labels = nullptr;
  EXPECT_NO_THROW(r = planner_->processFrame(frame));
  EXPECT_EQ(r.status, FrameStatus::kRejected);
  // A depth image of the wrong size, and a non-finite pose.
  DepthImage wrong(10, 10, 2.0f);
  frame.depth = &wrong;
  EXPECT_EQ(planner_->processFrame(frame).status, FrameStatus::kRejected);
  Frame nan_pose(2.0f, blood_, 0.0, Vec3(0, 0, 1));
  nan_pose.frame.body.position_W.x() = std::nan("");
  EXPECT_EQ(planner_->processFrame(nan_pose.frame).status, FrameStatus::kRejected);
  EXPECT_EQ(planner_->rejectedFrames(), 4);
  EXPECT_EQ(known(), 0.0);
  EXPECT_TRUE(planner_->planningRecords().empty()) << "a rejected frame must not plan";
  expectRecovers(0.1);
}

TEST_F(FrameFaults, FrameOutOfOrderIsRejected) {
  Frame first(2.5f, blood_, 1.0);
  ASSERT_EQ(planner_->processFrame(first.frame).status, FrameStatus::kIntegrated);
  const double known_before = known();
  const auto records_before = planner_->planningRecords().size();
  // An older frame of a wall at another depth: integrating it would change the map.
  for (const double t : {0.5, 1.0}) {
    Frame old(1.0f, blood_, t);
    const FrameResult r = planner_->processFrame(old.frame);
    EXPECT_EQ(r.status, FrameStatus::kRejected) << "t = " << t;
    EXPECT_NE(r.message.find("out of order"), std::string::npos) << r.message;
  }
  EXPECT_EQ(known(), known_before);
  EXPECT_EQ(planner_->planningRecords().size(), records_before);
  expectRecovers(1.1);
}

TEST_F(FrameFaults, PoseJumpIsRejectedAndALastingJumpAcceptedNextFrame) {
  Frame first(2.5f, blood_, 0.0);
  ASSERT_EQ(planner_->processFrame(first.frame).status, FrameStatus::kIntegrated);
  const double known_before = known();
  Frame jumped(1.0f, blood_, 0.1, Vec3(4.0, 0.5, 1.0));
  const FrameResult r = planner_->processFrame(jumped.frame);
  EXPECT_EQ(r.status, FrameStatus::kRejected);
  EXPECT_NE(r.message.find("pose jump"), std::string::npos) << r.message;
  EXPECT_EQ(known(), known_before) << "a jumped pose must not write into the map";
  // The estimate stays at the new pose (a relocalisation): accepted from the next frame on.
  expectRecovers(0.2, Vec3(4.0, 0.5, 1.0));
  EXPECT_GT(known(), known_before);
  // A yaw jump as well.
  const double known_after = known();
  Frame turned(1.0f, blood_, 0.3, Vec3(4.0, 0.5, 1.0));
  turned.frame.body.yaw_rad = 2.0;
  const FrameResult t = planner_->processFrame(turned.frame);
  EXPECT_EQ(t.status, FrameStatus::kRejected);
  EXPECT_NE(t.message.find("pose jump"), std::string::npos) << t.message;
  EXPECT_EQ(known(), known_after);
  EXPECT_EQ(planner_->rejectedFrames(), 2);
}

TEST_F(FrameFaults, MissingLabelImageIntegratesDepthOnly) {
  Frame frame(2.5f, blood_, 0.0);
  frame.frame.labels = nullptr;
  FrameResult r;
  EXPECT_NO_THROW(r = planner_->processFrame(frame.frame));
  EXPECT_EQ(r.status, FrameStatus::kDepthOnly);
  EXPECT_NE(r.message.find("no label image"), std::string::npos) << r.message;
  EXPECT_GT(known(), 0.0) << "the depth is still integrated";
  EXPECT_EQ(planner_->priorities().numObserved(), 0);
  // A label image of another size than the depth: depth only as well.
  LabelImage small(8, 8, blood_);
  frame.frame.labels = &small;
  frame.frame.t_s = 0.1;
  EXPECT_EQ(planner_->processFrame(frame.frame).status, FrameStatus::kDepthOnly);
  EXPECT_EQ(planner_->priorities().numObserved(), 0);
  EXPECT_EQ(planner_->depthOnlyFrames(), 2);
  EXPECT_FALSE(planner_->planningRecords().empty()) << "depth-only frames still plan";
  expectRecovers(0.2);
  EXPECT_GT(planner_->priorities().numObserved(), 0);
}

}  // namespace
}  // namespace stem::planner
