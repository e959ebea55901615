#include "stem/gain/viewpoint_evaluator.h"

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"

namespace stem::gain {

void ViewpointEvaluatorConfig::validate() const {
  constexpr const char* kOwner = "ViewpointEvaluatorConfig";
  checkField(std::isfinite(gamma) && gamma >= 0.0, kOwner, "gamma", gamma,
             "must be finite and >= 0");
  checkField(std::isfinite(min_gain) && min_gain >= 0.0, kOwner, "min_gain", min_gain,
             "must be finite and >= 0");
}

ViewpointEvaluator::ViewpointEvaluator(const ViewpointEvaluatorConfig& config) : config_(config) {
  config_.validate();
}

double ViewpointEvaluator::transfer(double d) const {
  if (config_.gamma == 0.0 || !(d > 1.0)) return 1.0;
  return std::max(std::exp(config_.gamma * (d - 1.0)), 1.0);
}

double ViewpointEvaluator::gain(std::span<const VoxelAddress> visible,
                                const FrontierDiffusion& diffusion) const {
  if (config_.gamma == 0.0) return static_cast<double>(visible.size());
  double sum = 0.0;
  for (const VoxelAddress a : visible) sum += transfer(diffusion.value(a));
  return sum;
}

}  // namespace stem::gain
