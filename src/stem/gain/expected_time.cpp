#include "stem/gain/expected_time.h"

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"

namespace stem::gain {

ExpectedTimeWeights expectedTimeWeights(const map::OccupancyGrid& grid,
                                        const CameraIntrinsics& camera,
                                        std::span<const PlannerNode> nodes, double clue_mass,
                                        const RevealedVolumeConfig& rays) {
  checkField(std::isfinite(clue_mass) && clue_mass >= 0.0 && clue_mass <= 1.0,
             "expectedTimeWeights", "clue_mass", clue_mass, "must be in [0, 1]");
  ExpectedTimeWeights out;
  out.unknown_m3 = unknownVolume(grid);
  const double uniform = 1.0 - clue_mass;
  double revealed = 0.0, clue = 0.0;
  out.weights.reserve(nodes.size());
  for (const PlannerNode& node : nodes) {
    const double u = revealedUnknownVolume(grid, camera, node.position_W, node.yaw_rad, rays);
    revealed += u;
    clue += node.clue_share;
    out.weights.push_back((out.unknown_m3 > 0.0 ? uniform * u / out.unknown_m3 : 0.0) +
                          node.clue_share);
  }
  out.end_weight =
      (out.unknown_m3 > 0.0 ? uniform * std::max(0.0, out.unknown_m3 - revealed) / out.unknown_m3
                            : 0.0) +
      std::max(0.0, clue_mass - clue);
  const bool all_zero =
      std::all_of(out.weights.begin(), out.weights.end(), [](double w) { return w == 0.0; });
  if (all_zero && out.end_weight == 0.0) out.end_weight = 1.0;
  return out;
}

}  // namespace stem::gain
