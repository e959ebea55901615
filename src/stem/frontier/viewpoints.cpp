// Viewpoints of the frontier structure (fuel_spec.md 2.7-2.8): the level-camera visibility tests,
// FUEL's mean-bearing yaw, and the sampling of viewpoint candidates around a cluster
// (FrontierMap::sampleViewpoints / resampleViewpoints / isAdmissibleViewpoint). Detection,
// growth and splitting of the clusters are in frontier_map.cpp.

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"
#include "stem/frontier/frontier_map.h"

namespace stem::frontier {

namespace {

/// Frustum test of a level camera for an offset d = p - q, with cos/sin of the yaw.
inline bool inFrustum(const CameraIntrinsics& camera, const Vec3& d, double c, double s) {
  const double f = d.x() * c + d.y() * s;  // forward = optical z
  if (!(f >= camera.min_range_m) || f > camera.max_range_m) return false;
  const double l = -d.x() * s + d.y() * c;  // left = -optical x
  const double u = camera.cx - camera.fx * l / f;
  if (u < 0.0 || u >= camera.width) return false;
  const double v = camera.cy - camera.fy * d.z() / f;  // up = -optical y
  return v >= 0.0 && v < camera.height;
}

}  // namespace

bool isInLevelFrustum(const CameraIntrinsics& camera, const Vec3& position_W, double yaw_rad,
                      const Vec3& p_W) {
  return inFrustum(camera, p_W - position_W, std::cos(yaw_rad), std::sin(yaw_rad));
}

bool isVoxelVisible(const map::OccupancyGrid& grid, const CameraIntrinsics& camera,
                    const Vec3& position_W, double yaw_rad, VoxelAddress voxel) {
  const GridGeometry& g = grid.geometry();
  if (voxel < 0 || voxel >= g.numVoxels()) return false;
  const Vec3 p = g.indexToPosition(g.addressToIndex(voxel));
  if (!isInLevelFrustum(camera, position_W, yaw_rad, p)) return false;
  return grid.isSegmentClear(position_W, p, map::RayBlocking::kInflatedOrUnknown, true);
}

int visibleVoxels(const map::OccupancyGrid& grid, const CameraIntrinsics& camera,
                  const Vec3& position_W, double yaw_rad, std::span<const VoxelAddress> voxels,
                  std::vector<std::uint8_t>& visible) {
  visible.assign(voxels.size(), 0);
  int count = 0;
  for (std::size_t k = 0; k < voxels.size(); ++k) {
    if (isVoxelVisible(grid, camera, position_W, yaw_rad, voxels[k])) {
      visible[k] = 1;
      ++count;
    }
  }
  return count;
}

double meanBearingYaw(const Vec3& position_W, std::span<const Vec3> points_W) {
  if (points_W.empty()) return 0.0;
  Vec3 a = points_W[0] - position_W;
  if (a.norm() < 1e-12) return 0.0;
  a.normalize();
  double sum = 0.0;
  for (std::size_t k = 1; k < points_W.size(); ++k) {
    Vec3 b = points_W[k] - position_W;
    if (b.norm() < 1e-12) continue;
    b.normalize();
    const double angle = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
    sum += a.cross(b).z() >= 0 ? angle : -angle;
  }
  return wrapAngle(sum / static_cast<double>(points_W.size()) + std::atan2(a.y(), a.x()));
}

bool FrontierMap::isAdmissibleViewpoint(const map::OccupancyGrid& grid,
                                        const Vec3& position_W) const {
  if (!position_W.allFinite() || !grid.explorationBox().contains(position_W)) return false;
  if (grid.state(position_W) != map::VoxelState::kFree) return false;
  if (grid.isInflatedOccupied(position_W)) return false;
  const Index3 c = geometry_.positionToIndex(position_W);
  if (!grid.clearOfMapBorder(c)) return false;
  const int n =
      static_cast<int>(std::floor(config_.viewpoint_clearance_m / geometry_.resolution() + 1e-9));
  const int nz = std::max(1, static_cast<int>(std::floor(
                                 config_.viewpoint_clearance_z_m / geometry_.resolution() + 1e-9)));
  for (int dx = -n; dx <= n; ++dx) {
    for (int dy = -n; dy <= n; ++dy) {
      for (int dz = -nz; dz <= nz; ++dz) {
        const map::VoxelState s = grid.state(Index3(c.x() + dx, c.y() + dy, c.z() + dz));
        if (s == map::VoxelState::kUnknown || s == map::VoxelState::kOutside) return false;
      }
    }
  }
  return true;
}

std::optional<Vec3> FrontierMap::admissibleNear(const map::OccupancyGrid& grid,
                                                const Vec3& position_W) const {
  if (isAdmissibleViewpoint(grid, position_W)) return position_W;
  const double step = geometry_.resolution();
  const int n = static_cast<int>(std::floor(config_.viewpoint_height_search_m / step + 1e-9));
  for (int k = 1; k <= n; ++k) {
    for (const int sign : {1, -1}) {
      const Vec3 q = position_W + Vec3(0.0, 0.0, sign * k * step);
      if (isAdmissibleViewpoint(grid, q)) return q;
    }
  }
  return std::nullopt;
}

std::vector<Viewpoint> FrontierMap::sampleViewpoints(const map::OccupancyGrid& grid,
                                                     const Vec3& centroid_W,
                                                     std::span<const VoxelAddress> coverage_cells) {
  std::vector<Viewpoint> result;
  const CameraIntrinsics& cam = config_.camera;
  std::vector<Vec3> points;
  points.reserve(coverage_cells.size());
  for (VoxelAddress v : coverage_cells) {
    points.push_back(geometry_.indexToPosition(geometry_.addressToIndex(v)));
  }
  // Horizontal reach of the frustum: depth <= max range at up to the widest half angle.
  const double half_x =
      std::max(std::atan(cam.cx / cam.fx), std::atan((cam.width - cam.cx) / cam.fx));
  const double reach = half_x < kPi / 2 - 1e-6 ? cam.max_range_m / std::cos(half_x)
                                               : std::numeric_limits<double>::infinity();
  const double reach2 = reach * reach;
  // The vertical pre-filter below needs the principal point inside the image.
  const bool v_filter = cam.fy > 0 && cam.cy > 0 && cam.height - cam.cy > 0;

  std::vector<int> near;         // indices of points within reach of the candidate
  std::vector<std::int8_t> ray;  // per near point: -1 not cast, 0 blocked, 1 clear
  // Candidate yaws: [0] the mean bearing (per candidate), then the fixed search grid.
  std::vector<double> yaws(1, 0.0);
  if (config_.yaw_rule == YawRule::kCoverageSearch) {
    const int n_yaw = static_cast<int>(std::ceil(2.0 * kPi / config_.yaw_search_step_rad - 1e-9));
    for (int k = 0; k < n_yaw; ++k) yaws.push_back(-kPi + k * config_.yaw_search_step_rad);
  }
  std::vector<double> yaw_cos(yaws.size());
  std::vector<double> yaw_sin(yaws.size());
  for (std::size_t y = 1; y < yaws.size(); ++y) {
    yaw_cos[y] = std::cos(yaws[y]);
    yaw_sin[y] = std::sin(yaws[y]);
  }
  const int num_grid_yaws = static_cast<int>(yaws.size()) - 1;
  const int yaw_window =
      static_cast<int>(std::ceil(half_x / config_.yaw_search_step_rad - 1e-9)) + 2;
  std::vector<int> counts;

  const int steps = config_.viewpoint_radius_steps;
  const double dr =
      steps > 0 ? (config_.viewpoint_max_radius_m - config_.viewpoint_min_radius_m) / steps : 0.0;
  const int num_angles =
      std::max(1, static_cast<int>(std::ceil(2.0 * kPi / config_.viewpoint_angle_step_rad - 1e-9)));
  for (int s = 0; s <= steps; ++s) {
    const double radius = config_.viewpoint_min_radius_m + s * dr;
    for (int a = 0; a < num_angles; ++a) {
      const double phi = -kPi + a * config_.viewpoint_angle_step_rad;
      const std::optional<Vec3> admissible =
          admissibleNear(grid, centroid_W + radius * Vec3(std::cos(phi), std::sin(phi), 0.0));
      ++stats_.candidates_tested;
      if (!admissible) continue;
      const Vec3 q = *admissible;
      ++stats_.candidates_admissible;

      near.clear();
      for (std::size_t k = 0; k < points.size(); ++k) {
        const Vec3 d = points[k] - q;
        const double rho2 = d.head<2>().squaredNorm();
        if (rho2 > reach2) continue;
        // Points no yaw can see are left out (they would never be cast nor counted): the depth
        // along the optical axis is at most the horizontal distance, so a point too close, or
        // too high or too low for the vertical field of view at the largest possible depth,
        // fails the frustum test at every yaw. f_max has a relative margin far above rounding.
        const double f_max = std::min(cam.max_range_m, std::sqrt(rho2)) * (1.0 + 1e-6);
        if (f_max < cam.min_range_m) continue;
        if (v_filter &&
            (cam.fy * d.z() > cam.cy * f_max || -cam.fy * d.z() > (cam.height - cam.cy) * f_max)) {
          continue;
        }
        near.push_back(static_cast<int>(k));
      }
      ray.assign(near.size(), -1);
      const double mean_yaw = meanBearingYaw(q, points);
      yaws[0] = mean_yaw;
      yaw_cos[0] = std::cos(mean_yaw);
      yaw_sin[0] = std::sin(mean_yaw);
      // Covered-point count per candidate yaw. A point can only be in the frustum of yaws within
      // half_x of its bearing, so each point is tested against the grid yaws of that window only
      // (two steps of margin each side, for the rounding of the centre and an uneven last step);
      // the counts equal those of testing every yaw.
      counts.assign(yaws.size(), 0);
      for (std::size_t k = 0; k < near.size(); ++k) {
        const Vec3& p = points[static_cast<std::size_t>(near[k])];
        const Vec3 d = p - q;
        auto test = [&](std::size_t y) {
          if (!inFrustum(cam, d, yaw_cos[y], yaw_sin[y])) return;
          if (ray[k] < 0) {
            ++stats_.rays_cast;
            ray[k] = grid.isSegmentClear(q, p, map::RayBlocking::kInflatedOrUnknown, true) ? 1 : 0;
          }
          counts[y] += ray[k];
        };
        // Once its ray is known to be blocked a point adds nothing at any yaw: stop testing it.
        test(0);
        if (ray[k] == 0 || num_grid_yaws == 0) continue;
        if (2 * yaw_window + 1 >= num_grid_yaws) {
          for (int y = 1; y <= num_grid_yaws && ray[k] != 0; ++y) test(static_cast<std::size_t>(y));
          continue;
        }
        const double bearing = std::atan2(d.y(), d.x());
        const int centre =
            static_cast<int>(std::lround((bearing + kPi) / config_.yaw_search_step_rad));
        // Grid yaws centre - yaw_window ... centre + yaw_window, wrapped into [0, num_grid_yaws).
        int g = centre - yaw_window;
        while (g < 0) g += num_grid_yaws;
        while (g >= num_grid_yaws) g -= num_grid_yaws;
        for (int o = -yaw_window; o <= yaw_window && ray[k] != 0; ++o) {
          test(static_cast<std::size_t>(g) + 1);
          if (++g == num_grid_yaws) g = 0;
        }
      }
      int best = -1;
      double best_yaw = mean_yaw;
      for (std::size_t y = 0; y < yaws.size(); ++y) {
        if (counts[y] > best) {
          best = counts[y];
          best_yaw = yaws[y];
        }
      }
      if (best < config_.min_coverage) continue;
      Viewpoint vp;
      vp.position_W = q;
      vp.yaw_rad = wrapAngle(best_yaw);
      const double c = std::cos(best_yaw);
      const double sn = std::sin(best_yaw);
      for (std::size_t k = 0; k < near.size(); ++k) {
        const std::size_t idx = static_cast<std::size_t>(near[k]);
        if (ray[k] == 1 && inFrustum(cam, points[idx] - q, c, sn)) {
          vp.covered.push_back(coverage_cells[idx]);
        }
      }
      std::sort(vp.covered.begin(), vp.covered.end());
      result.push_back(std::move(vp));
    }
  }
  std::stable_sort(result.begin(), result.end(), [](const Viewpoint& a, const Viewpoint& b) {
    return a.coverage() > b.coverage();
  });
  if (static_cast<int>(result.size()) > config_.max_viewpoints_per_cluster) {
    result.resize(static_cast<std::size_t>(config_.max_viewpoints_per_cluster));
  }
  for (Viewpoint& vp : result) vp.id = next_viewpoint_id_++;
  return result;
}

void FrontierMap::resampleViewpoints(const map::OccupancyGrid& grid,
                                     std::span<const ClusterId> ids) {
  if (grid.geometry() != geometry_) {
    fail(
        "FrontierMap::resampleViewpoints: the occupancy grid's geometry differs from the one the "
        "frontier map was built for");
  }
  for (ClusterId id : ids) {
    if (find(id) == nullptr) fail("FrontierMap::resampleViewpoints: no cluster with id ", id);
  }
  added_.clear();
  removed_.clear();
  for (ClusterId id : ids) {
    auto it = std::lower_bound(clusters_.begin(), clusters_.end(), id,
                               [](const FrontierCluster& k, ClusterId x) { return k.id < x; });
    if (it == clusters_.end() || it->id != id) continue;  // listed twice
    FrontierCluster k = std::move(*it);
    clusters_.erase(it);
    removed_.push_back(id);
    k.id = next_cluster_id_++;
    k.viewpoints = sampleViewpoints(grid, k.centroid_W, k.coverage_cells);
    const std::int32_t slot = owner_.get(k.voxels.front());
    STEM_ASSERT(slot >= 0, "cluster voxel without component");
    for (ClusterId& cid : components_[static_cast<std::size_t>(slot)].clusters) {
      if (cid == id) cid = k.id;
    }
    added_.push_back(k.id);
    clusters_.push_back(std::move(k));
  }
  std::sort(removed_.begin(), removed_.end());
}

}  // namespace stem::frontier
