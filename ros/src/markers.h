#pragma once
// RViz markers of the planner state (no node handle; tested without a roscore). Namespaces:
// "occupied" (cube list of occupied voxels in the exploration box), "frontiers" (cube list of
// frontier voxels coloured by the diffusion value D, blue = 1 to red = p_max), "viewpoints"
// (spheres of the planner nodes, diameter growing with the gain), "tour" (line strip from the
// body through the tour's viewpoints), "objects" (boxes of the semantic objects). All in W.

#include <visualization_msgs/MarkerArray.h>

#include <string>

#include "planner_adapter.h"
#include "stem/core/pose.h"

namespace stem::ros1 {

visualization_msgs::MarkerArray plannerMarkers(const PlannerView& view, const Pose& body,
                                               double t_s, const std::string& world_frame);

}  // namespace stem::ros1
