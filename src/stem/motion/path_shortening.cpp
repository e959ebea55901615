#include "stem/motion/path_shortening.h"

#include <cmath>

#include "stem/core/error.h"

namespace stem::motion {

void ShorteningConfig::validate() const {
  checkField(std::isfinite(max_segment_m) && max_segment_m > 0, "ShorteningConfig", "max_segment_m",
             max_segment_m, "must be finite and > 0 m");
}

std::vector<Vec3> shortenPath(const map::OccupancyGrid& grid, std::span<const Vec3> path_W,
                              const ShorteningConfig& config) {
  config.validate();
  if (path_W.size() < 2) return {path_W.begin(), path_W.end()};
  std::vector<Vec3> out{path_W.front()};
  for (std::size_t i = 1; i + 1 < path_W.size(); ++i) {
    const Vec3& last = out.back();
    if ((path_W[i] - last).norm() > config.max_segment_m ||
        !isSegmentTraversable(grid, last, path_W[i + 1], config.unknown,
                              config.confine_to_exploration_box)) {
      out.push_back(path_W[i]);
    }
  }
  out.push_back(path_W.back());
  if (out.size() == 2) out.insert(out.begin() + 1, 0.5 * (out[0] + out[1]));
  return out;
}

}  // namespace stem::motion
