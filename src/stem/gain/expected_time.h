#pragma once
// Route weights of the expected-time objective (planner SearchConfig::expected_time, issue 13).
//
// The target belief is a uniform prior of mass 1 - M over the exploration box's unknown volume U
// plus the clue part M, which SemanticGain spreads over the frontier cells by their clue evidence
// (PlannerNode::clue_share, SemanticGain::clueMass). A node reveals the unknown volume u_i that its
// viewpoint sees (revealed_volume.h) and its clue share c_i:
//
//   w_i   = (1 - M) u_i / U + c_i
//   w_end = (1 - M) max(0, U - sum_i u_i) / U + max(0, M - sum_i c_i)
//
// w_end is the belief that no current node reveals; it is the weight of the arrival at the route's
// end (route::RouteProblem::end_weight): a target out there is found no earlier than the end of
// the tour. sum_i w_i + w_end = 1 (up to the overlap of viewpoints, which makes sum_i u_i an upper
// bound), so the WMLP value is a lower bound of the expected time to find the target under the
// belief. With no unknown volume left and no clue mass the weights are all 0 and w_end is 1 (the
// shortest path).

#include <span>
#include <vector>

#include "stem/core/camera.h"
#include "stem/gain/revealed_volume.h"
#include "stem/gain/semantic_gain.h"
#include "stem/map/occupancy_grid.h"

namespace stem::gain {

struct ExpectedTimeWeights {
  std::vector<double> weights;  ///< w_i, parallel to the nodes
  double end_weight = 0.0;      ///< w_end
  double unknown_m3 = 0.0;      ///< U
};

/// Weights of `nodes` (see the file comment); clue_mass = M in [0, 1] (throws stem::Error
/// otherwise). `camera` is the coverage camera of the viewpoints (FrontierConfig::camera).
ExpectedTimeWeights expectedTimeWeights(const map::OccupancyGrid& grid,
                                        const CameraIntrinsics& camera,
                                        std::span<const PlannerNode> nodes, double clue_mass,
                                        const RevealedVolumeConfig& rays = {});

}  // namespace stem::gain
