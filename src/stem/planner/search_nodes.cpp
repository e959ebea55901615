// The planner nodes that are not frontier viewpoints (SearchPlanner, search_planner.h): target
// sightings (gain/target_sightings.h), the original's object viewpoints, and FUEL's local
// refinement of the tour's first goal.

#include <algorithm>

#include "stem/planner/search_planner.h"
#include "stem/route/local_refinement.h"

namespace stem::planner {

SearchPlanner::SightingNodes SearchPlanner::addSightingNodes(
    double t_s, const Vec3& from_W, std::vector<gain::PlannerNode>& nodes) {
  SightingNodes out;
  out.first = nodes.size();
  out.lent.assign(out.first, 0);
  if (!sightings_ || target_found_time_) return out;
  for (const gain::TargetSighting& s : sightings_->sightings()) {
    if (!s.open) continue;
    const bool postponed = s.postponed_until_s > t_s;
    if (const auto vp = postponed ? std::nullopt
                                  : sightings_->viewpoint(s.id, *occupancy_, *frontiers_, from_W)) {
      nodes.push_back(gain::PlannerNode{frontier::kNoCluster, next_object_node_id_++,
                                        vp->position_W, vp->yaw_rad, 0.0, 0});
      out.sighting.push_back(s.id);
      continue;
    }
    double nearest = sightings_->config().approach_radius_m;
    std::size_t nearest_node = out.first;
    for (std::size_t i = 0; i < out.first; ++i) {
      const double d = (nodes[i].position_W - s.position_W).norm();
      if (d <= nearest) nearest = d, nearest_node = i;
    }
    if (nearest_node < out.first) ++out.lent[nearest_node];
  }
  return out;
}

void SearchPlanner::weighSightings(const SightingNodes& sighting_nodes,
                                   route::RouteProblem& problem,
                                   std::vector<gain::PlannerNode>& nodes) const {
  const bool lent_any = std::any_of(sighting_nodes.lent.begin(), sighting_nodes.lent.end(),
                                    [](int lent) { return lent > 0; });
  if (sighting_nodes.sighting.empty() && !lent_any) return;
  // An open sighting holds the belief b, everything else 1 - b: relative to the other weights
  // together (W), a sighting's belief weighs b / (1 - b) W (1 when W is 0).
  double rest = problem.end_weight;
  for (std::size_t i = 0; i < sighting_nodes.first; ++i) rest += problem.weights[i + 1];
  const double b = sightings_->config().belief;
  const double weight = rest > 0.0 ? b / (1.0 - b) * rest : 1.0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const int lent = i < sighting_nodes.first ? sighting_nodes.lent[i] : 1;
    if (lent == 0) continue;
    problem.weights[i + 1] += lent * weight;
    nodes[i].gain = problem.weights[i + 1];
  }
}

std::vector<gain::PlannerNode> SearchPlanner::objectNodes() {
  const std::vector<gain::ObjectViewpoint>& viewpoints = object_viewpoints_->update(
      objects_->objects(), object_bound_, *occupancy_, *frontiers_, gain_->diffusion());
  object_bound_ = IndexBox{};
  std::vector<gain::PlannerNode> out;
  for (const gain::ObjectViewpoint& vp : viewpoints) {
    // Object viewpoints move when objects merge: fresh travel-time ids every iteration.
    out.push_back(gain::PlannerNode{frontier::kNoCluster, next_object_node_id_++, vp.position_W,
                                    vp.yaw_rad, vp.gain, 0});
  }
  return out;
}

gain::PlannerNode SearchPlanner::refinedGoal(const std::vector<gain::PlannerNode>& nodes,
                                             const std::vector<int>& order,
                                             const motion::MotionStart& start) {
  const gain::PlannerNode& first = nodes[static_cast<std::size_t>(order[1] - 1)];
  std::vector<route::RefinementCluster> tour;
  for (std::size_t k = 1; k < order.size(); ++k) {
    const gain::PlannerNode& node = nodes[static_cast<std::size_t>(order[k] - 1)];
    const frontier::FrontierCluster* cluster = frontiers_->find(node.cluster);
    const gain::ClusterGains* gains = gain_->clusterGains(node.cluster);
    route::RefinementCluster rc;
    if (cluster != nullptr && gains != nullptr) {
      for (std::size_t v = 0; v < cluster->viewpoints.size(); ++v) {
        if (!gain_->evaluator().keeps(gains->gains[v])) continue;
        rc.viewpoints.push_back(route::RefinementViewpoint{
            cluster->viewpoints[v].position_W, cluster->viewpoints[v].yaw_rad, gains->gains[v]});
      }
    }
    if (rc.viewpoints.empty()) {
      rc.viewpoints.push_back(route::RefinementViewpoint{node.position_W, node.yaw_rad, node.gain});
    }
    tour.push_back(std::move(rc));
  }
  route::LocalRefinementConfig rc;
  rc.limits = config_.motion.limits;
  const route::RefinementResult r = route::refineLocalTour(
      route::RefinementStart{start.position_W, start.yaw_rad, start.velocity_W}, tour, rc);
  gain::PlannerNode goal = first;
  goal.position_W = r.goal.position_W;
  goal.yaw_rad = r.goal.yaw_rad;
  goal.gain = r.goal.gain;
  return goal;
}

}  // namespace stem::planner
