#pragma once
// Semantic viewpoint gain of the STEM paper ("Viewpoint Evaluation"):
//
//   Phi(f) = max(exp(gamma (D(f) - 1)), 1),    I(nu) = sum_{f in F_nu} Phi(f),
//
// where F_nu is the set of frontier voxels visible from viewpoint nu (rays through known free space
// only, inside the frustum and range; frontier::isVoxelVisible) and D the frontier diffusion.
// Gains are doubles: Phi(8) = exp(28) ~ 1.4e12 with gamma = 4, which overflowed the 32-bit and
// 16-bit integers of the original implementation (stem_original.md 3.2).
//
// Thread-safety: const methods are safe to call concurrently.

#include <span>

#include "stem/core/grid.h"
#include "stem/gain/frontier_diffusion.h"

namespace stem::gain {

/// Parameters of the viewpoint evaluation. Defaults: the paper's table (gamma 4, I_min 10).
struct ViewpointEvaluatorConfig {
  double gamma = 4.0;  ///< semantic weight of the transfer function, finite and >= 0
  /// I_min: viewpoints with I(nu) < min_gain are dropped (not planner nodes). Finite and >= 0.
  double min_gain = 10.0;

  /// Throws stem::Error naming ViewpointEvaluatorConfig.<field>, its value and the accepted range.
  void validate() const;
};

class ViewpointEvaluator {
 public:
  /// Validates the config (throws stem::Error).
  explicit ViewpointEvaluator(const ViewpointEvaluatorConfig& config);

  const ViewpointEvaluatorConfig& config() const { return config_; }

  /// Phi(D) = max(exp(gamma (D - 1)), 1); exactly 1 for gamma = 0 or D <= 1. Non-decreasing in D.
  double transfer(double d) const;
  /// I(nu) = sum of transfer(D(f)) over the visible frontier voxels `visible` (addresses of the
  /// diffusion's grid; duplicates count twice, so pass a set). With gamma = 0 this is exactly
  /// visible.size().
  double gain(std::span<const VoxelAddress> visible, const FrontierDiffusion& diffusion) const;
  /// True when a gain passes the I_min filter (gain >= min_gain).
  bool keeps(double gain) const { return gain >= config_.min_gain; }

 private:
  ViewpointEvaluatorConfig config_;
};

}  // namespace stem::gain
