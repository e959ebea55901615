// Priority images (stem_node ~semantic_input priority) against label images, at the adapter level
// without a roscore: a whole simulated mission fed the priority image of each label image (through
// encodePriority / decodePriority) must fly exactly as the mission fed the label images.

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "conversions.h"
#include "planner_adapter.h"
#include "sim_adapter.h"

namespace stem::ros1 {
namespace {

const std::string kRoom = std::string(STEM_SOURCE_DIR) + "/tests/data/mission/room.yaml";
const std::string kRoomPriorities =
    std::string(STEM_SOURCE_DIR) + "/ros/test/data/room_priorities.yaml";

struct Flight {
  std::vector<Pose> poses;              ///< flown pose per frame
  std::optional<double> t_star;         ///< ground truth (simulator)
  std::optional<double> planner_found;  ///< the planner's own detection
  int bad_frames = 0;
};

Flight fly(const std::string& priorities, bool priority_input) {
  SimParams sim_params;
  sim_params.scene = kRoom;
  sim_params.method = "stem";
  sim_params.stop_on_target = true;
  sim_params.time_limit_s = 60;
  SimAdapter sim(sim_params);
  PlannerParams params;
  params.scene = kRoom;
  params.priorities = priorities;
  params.stop_on_target = true;
  params.priority_input = priority_input;
  PlannerAdapter planner(params);
  CameraModel camera{sim.fullCamera(), sim.stride()};
  planner.start(camera.image(), camera.stride);
  Flight flight;
  bool sent = false;
  const SimResult result = sim.run([&](const SimFrame& frame) {
    LabelImage semantic = *frame.labels;
    if (priority_input) {
      const sensor_msgs::Image msg = encodePriority(planner.priorityImage(*frame.labels), {});
      if (!decodePriority(msg, planner.pMax(), semantic).empty()) ++flight.bad_frames;
    }
    PlannerFrame in;
    in.t_s = frame.t_s;
    in.depth = frame.depth;
    in.labels = &semantic;
    in.T_W_B = frame.pose.toTransform();
    in.body = frame.pose;
    in.velocity_W = frame.velocity_W;
    const PlannerOutcome outcome = planner.process(in);
    if (outcome.frame != "integrated") ++flight.bad_frames;
    flight.poses.push_back(frame.pose);
    SimCommand command;
    if ((outcome.planned || !sent) && !planner.trajectory().empty()) {
      command.trajectory = planner.trajectory();
      sent = true;
    }
    command.finished = planner.finished();
    return command;
  });
  flight.t_star = result.time_to_target_s;
  flight.planner_found = planner.targetFoundTime();
  return flight;
}

TEST(PriorityInput, APriorityImageDrivesTheMissionAsItsLabelImage) {
  const Flight labels = fly(kRoomPriorities, false);
  const Flight priority = fly(kRoomPriorities, true);
  ASSERT_TRUE(labels.t_star.has_value());
  ASSERT_TRUE(labels.planner_found.has_value());
  EXPECT_EQ(labels.bad_frames, 0);
  EXPECT_EQ(priority.bad_frames, 0);
  EXPECT_EQ(priority.t_star, labels.t_star);
  EXPECT_EQ(priority.planner_found, labels.planner_found);
  ASSERT_EQ(priority.poses.size(), labels.poses.size());
  for (std::size_t k = 0; k < labels.poses.size(); ++k) {
    ASSERT_EQ(priority.poses[k].position_W, labels.poses[k].position_W) << "frame " << k;
    ASSERT_EQ(priority.poses[k].yaw_rad, labels.poses[k].yaw_rad) << "frame " << k;
  }
}

TEST(PriorityInput, IdentityTableUsesTheMethodsScale) {
  PlannerParams params;
  params.scene = kRoom;
  params.priority_input = true;
  PlannerAdapter planner(params);
  EXPECT_EQ(planner.pMax(), 8);
  EXPECT_TRUE(planner.priorityInput());
  LabelImage labels(2, 1, 0);
  labels.at(1, 0) = 1;  // segmentation value of the first label: its priority under the table
  const PriorityMask mask = planner.priorityImage(labels);
  EXPECT_EQ(mask.at(0, 0), 0);
  EXPECT_GE(mask.at(1, 0), 1);
  EXPECT_LE(mask.at(1, 0), 8);
}

TEST(PriorityInput, WithAClueAtPMaxTheTargetIsAmbiguous) {
  // The built-in tables give the blood clue p_max as well: in a priority image it looks like the
  // target, so the planner declares the target found where the human is not in view (the
  // simulator's ground truth), and stops there (docs/ros.md states this limit). Fed the labels,
  // the planner's detection is the ground truth's.
  const Flight labels = fly("", false);
  const Flight priority = fly("", true);
  ASSERT_TRUE(labels.planner_found.has_value());
  ASSERT_TRUE(labels.t_star.has_value());
  EXPECT_EQ(*labels.planner_found, *labels.t_star);
  ASSERT_TRUE(priority.planner_found.has_value());
  EXPECT_TRUE(!priority.t_star.has_value() || *priority.t_star > *priority.planner_found);
}

}  // namespace
}  // namespace stem::ros1
