// Markers of a planner after one synthetic frame (a wall 2 m ahead), no roscore. Also exercises
// PlannerAdapter (the C++20 side) from a C++17 translation unit.

#include "markers.h"

#include <gtest/gtest.h>

#include <map>

#include "planner_adapter.h"
#include "stem/core/scaled_camera.h"

namespace stem::ros1 {
namespace {

TEST(PlannerMarkers, ShowsTheWallAndEveryNamespace) {
  PlannerParams params;
  params.map_bounds = AlignedBox{Vec3(-2, -4, -0.2), Vec3(10, 4, 2.0)};
  params.exploration_box = AlignedBox{Vec3(-2, -4, 0), Vec3(10, 4, 1.8)};
  PlannerAdapter adapter(params);
  const CameraIntrinsics camera = scaledCamera(CameraIntrinsics{}, 8);  // 106 x 60
  adapter.start(camera, 8);
  ASSERT_TRUE(adapter.started());
  const DepthImage depth(camera.width, camera.height, 2.0f);
  const LabelImage labels(camera.width, camera.height, 0);
  PlannerFrame frame;
  frame.depth = &depth;
  frame.labels = &labels;
  frame.body = Pose{Vec3(0, 0, 1), 0.0};
  frame.T_W_B = frame.body.toTransform();
  const PlannerOutcome outcome = adapter.process(frame);
  EXPECT_EQ(outcome.frame, "integrated") << outcome.message;
  EXPECT_EQ(adapter.searchState(), "searching");

  const PlannerView view = adapter.view();
  const auto array = plannerMarkers(view, frame.body, 0.0, "world");
  std::map<std::string, std::size_t> points;
  for (const auto& m : array.markers) {
    EXPECT_EQ(m.header.frame_id, "world");
    points[m.ns] += m.points.size();
  }
  for (const char* ns : {"occupied", "frontiers", "tour", "objects"}) {
    EXPECT_EQ(points.count(ns), 1u) << ns;
  }
  EXPECT_EQ(points["occupied"], view.occupied.size());
  EXPECT_GT(view.occupied.size(), 50u);
  EXPECT_EQ(points["frontiers"], view.frontier.size());
  EXPECT_EQ(points["tour"], view.tour.size() + 1);                            // starts at the body
  for (const Vec3& p : view.occupied) EXPECT_NEAR(p.x(), 2.0 + 0.065, 0.25);  // the wall
}

}  // namespace
}  // namespace stem::ros1
