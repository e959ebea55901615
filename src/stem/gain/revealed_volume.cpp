#include "stem/gain/revealed_volume.h"

#include <cmath>

#include "stem/core/error.h"

namespace stem::gain {

void RevealedVolumeConfig::validate() const {
  if (azimuth_rays < 1) {
    fail("RevealedVolumeConfig.azimuth_rays = ", azimuth_rays, ": must be >= 1");
  }
  if (elevation_rays < 1) {
    fail("RevealedVolumeConfig.elevation_rays = ", elevation_rays, ": must be >= 1");
  }
}

double revealedUnknownVolume(const map::OccupancyGrid& grid, const CameraIntrinsics& camera,
                             const Vec3& position_W, double yaw_rad,
                             const RevealedVolumeConfig& config) {
  config.validate();
  if (!position_W.allFinite() || !std::isfinite(yaw_rad)) {
    fail("revealedUnknownVolume: non-finite viewpoint (", position_W.transpose(), ", ", yaw_rad,
         ")");
  }
  const GridGeometry& g = grid.geometry();
  const double half_az = camera.halfFovX();
  const double half_el = camera.halfFovY();
  const double d_az = 2.0 * half_az / config.azimuth_rays;
  const double d_el = 2.0 * half_el / config.elevation_rays;
  const double dr = 0.5 * g.resolution();
  // (+1e-9: 2.8 / 0.05 is 55.99999... in floating point)
  const int steps =
      static_cast<int>(std::floor((camera.max_range_m - camera.min_range_m) / dr + 1e-9));
  double volume = 0.0;
  for (int e = 0; e < config.elevation_rays; ++e) {
    const double el = -half_el + (e + 0.5) * d_el;
    const double cos_el = std::cos(el);
    const double cell = cos_el * d_az * d_el * dr;  // times r^2: the spherical cell's volume
    for (int a = 0; a < config.azimuth_rays; ++a) {
      const double az = yaw_rad - half_az + (a + 0.5) * d_az;
      const Vec3 direction(cos_el * std::cos(az), cos_el * std::sin(az), std::sin(el));
      for (int k = 0; k < steps; ++k) {
        const double r = camera.min_range_m + (k + 0.5) * dr;
        const Vec3 p = position_W + r * direction;
        if (!g.contains(p)) break;
        const Index3 i = g.positionToIndex(p);
        if (!grid.inExplorationBox(i)) break;
        const map::VoxelState s = grid.state(i);
        if (s == map::VoxelState::kOccupied) break;
        if (s == map::VoxelState::kUnknown) volume += r * r * cell;
      }
    }
  }
  return volume;
}

double unknownVolume(const map::OccupancyGrid& grid) {
  const map::ExplorationCounts& c = grid.explorationCounts();
  const double r = grid.geometry().resolution();
  return static_cast<double>(c.total - c.known) * r * r * r;
}

}  // namespace stem::gain
