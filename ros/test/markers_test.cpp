// Markers of a planner after one synthetic frame (a wall 2 m ahead), no roscore.

#include "markers.h"

#include <gtest/gtest.h>

#include <map>

#include "stem/planner/planner_config.h"

namespace stem::ros1 {
namespace {

TEST(PlannerMarkers, ShowsTheWallAndEveryNamespace) {
  CameraIntrinsics camera = planner::scaledCamera(CameraIntrinsics{}, 8);  // 106 x 60
  const planner::PlannerConfig config =
      planner::configForImageStride(planner::loadMethod("stem"), 8);
  const AlignedBox map(Vec3(-2, -4, -0.2), Vec3(10, 4, 2.0));
  const AlignedBox box(Vec3(-2, -4, 0), Vec3(10, 4, 1.8));
  const Transform T_B_C = cameraMount(Vec3(0.065, 0, 0.065));
  planner::SearchPlanner planner(config, map, box, camera, T_B_C, PriorityTable::earthquake(), 0);
  const DepthImage depth(camera.width, camera.height, 2.0f);
  const LabelImage labels(camera.width, camera.height, 0);
  planner::SensorFrame frame;
  frame.depth = &depth;
  frame.labels = &labels;
  frame.body = Pose{Vec3(0, 0, 1), 0.0};
  frame.T_W_C = frame.body.toTransform() * T_B_C;
  ASSERT_TRUE(planner.processFrame(frame).integrated());

  const auto array = plannerMarkers(planner, frame.body, 0.0, "world");
  std::map<std::string, std::size_t> points;
  for (const auto& m : array.markers) {
    EXPECT_EQ(m.header.frame_id, "world");
    points[m.ns] += m.points.size();
  }
  for (const char* ns : {"occupied", "frontiers", "tour", "objects"}) EXPECT_EQ(points.count(ns), 1u) << ns;
  EXPECT_GT(points["occupied"], 50u);
  EXPECT_GE(points["tour"], 1u);  // starts at the body
  for (const auto& m : array.markers) {
    if (m.ns != "occupied") continue;
    for (const auto& p : m.points) {
      EXPECT_NEAR(p.x, 2.0 + 0.065, 0.25);  // the wall, within a voxel or two
    }
  }
}

}  // namespace
}  // namespace stem::ros1
