#include "stem/gain/target_sightings.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "stem/core/error.h"
#include "stem/core/pose.h"

namespace stem::gain {

void TargetSightingConfig::validate() const {
  constexpr const char* kOwner = "TargetSightingConfig";
  checkField(std::isfinite(belief) && belief > 0.0 && belief < 1.0, kOwner, "belief", belief,
             "must be in (0, 1)");
  checkField(min_pixels >= 1, kOwner, "min_pixels", min_pixels, "must be >= 1");
  checkField(std::isfinite(range_m) && range_m > 0.0, kOwner, "range_m", range_m,
             "must be finite and > 0 m");
  checkField(std::isfinite(merge_radius_m) && merge_radius_m > 0.0, kOwner, "merge_radius_m",
             merge_radius_m, "must be finite and > 0 m");
  checkField(std::isfinite(close_range_m) && close_range_m > 0.0, kOwner, "close_range_m",
             close_range_m, "must be finite and > 0 m");
  checkField(std::isfinite(max_age_s) && max_age_s > 0.0, kOwner, "max_age_s", max_age_s,
             "must be finite and > 0 s");
  checkField(std::isfinite(approach_radius_m) && approach_radius_m > 0.0, kOwner,
             "approach_radius_m", approach_radius_m, "must be finite and > 0 m");
  checkField(!ring_radii_m.empty(), kOwner, "ring_radii_m", ring_radii_m.size(),
             "must hold at least one radius");
  for (const double r : ring_radii_m) {
    checkField(std::isfinite(r) && r > 0.0 && r <= close_range_m, kOwner, "ring_radii_m", r,
               "each must be in (0, close_range_m] m");
  }
  checkField(!height_offsets_m.empty(), kOwner, "height_offsets_m", height_offsets_m.size(),
             "must hold at least one offset");
  for (const double h : height_offsets_m) {
    checkField(std::isfinite(h), kOwner, "height_offsets_m", h, "each must be finite");
  }
  checkField(std::isfinite(image_margin) && image_margin >= 0.0 && image_margin < 0.5, kOwner,
             "image_margin", image_margin, "must be in [0, 0.5)");
  checkField(num_azimuths >= 1 && num_azimuths <= 360, kOwner, "num_azimuths", num_azimuths,
             "must be in [1, 360]");
}

TargetSightings::TargetSightings(const TargetSightingConfig& config, const CameraIntrinsics& camera,
                                 const Transform& T_B_C)
    : config_(config), camera_(camera), T_B_C_(T_B_C) {
  config_.validate();
  camera_.validate();
}

bool TargetSightings::inImage(const Transform& T_W_C, const Vec3& p_W) const {
  const std::optional<Vec2> uv = camera_.project(T_W_C.inverse() * p_W);
  if (!uv) return false;
  const double mu = config_.image_margin * camera_.width;
  const double mv = config_.image_margin * camera_.height;
  return uv->x() >= mu && uv->x() <= camera_.width - mu && uv->y() >= mv &&
         uv->y() <= camera_.height - mv;
}

bool TargetSightings::seesTarget(const map::OccupancyGrid& grid, const Transform& T_W_C,
                                 const TargetSighting& sighting, map::RayBlocking rule) const {
  const std::vector<VoxelAddress>& voxels = sighting.voxels;
  const std::size_t stride = std::max<std::size_t>(1, voxels.size() / kLineOfSightSamples);
  const Vec3 camera_W = T_W_C.translation();
  for (std::size_t k = 0; k < voxels.size(); k += stride) {
    const Vec3 p_W = grid.geometry().indexToPosition(grid.geometry().addressToIndex(voxels[k]));
    if (!inImage(T_W_C, p_W)) continue;
    const map::RayCastResult ray = grid.castRay(camera_W, p_W, rule, true);
    if (!ray.blocked) return true;
    if (ray.blocking_state == map::VoxelState::kOutside) continue;
    const VoxelAddress hit = grid.geometry().indexToAddress(ray.blocking_index);
    if (std::binary_search(voxels.begin(), voxels.end(), hit)) return true;
  }
  return false;
}

void TargetSightings::observe(const DepthImage& depth, const LabelImage& labels,
                              SegmentationValue target, const Transform& T_W_C, double t_s,
                              const map::OccupancyGrid& grid) {
  if (target == kBackground || depth.empty() || !depth.sameShape(labels) ||
      !depth.sameShape(camera_.width, camera_.height)) {
    return;
  }
  Vec3 sum = Vec3::Zero();
  int count = 0;
  std::vector<VoxelAddress> voxels;
  const GridGeometry& geometry = grid.geometry();
  for (int v = 0; v < depth.height(); ++v) {
    for (int u = 0; u < depth.width(); ++u) {
      if (labels.at(u, v) != target) continue;
      const float d = depth.at(u, v);
      if (!std::isfinite(d) || d < camera_.min_range_m || d > config_.range_m) continue;
      const Vec3 p_W = T_W_C * (camera_.pixelRay(u, v) * static_cast<double>(d));
      sum += p_W;
      ++count;
      const Index3 i = geometry.positionToIndex(p_W);
      if (geometry.contains(i)) voxels.push_back(geometry.indexToAddress(i));
    }
  }
  std::sort(voxels.begin(), voxels.end());
  voxels.erase(std::unique(voxels.begin(), voxels.end()), voxels.end());
  const Vec3 camera_W = T_W_C.translation();
  // Close what this frame looked at closely (the target is not detected in it).
  for (TargetSighting& s : sightings_) {
    if (!s.open) continue;
    if (t_s - s.opened_s > config_.max_age_s) {
      s.open = false;
      continue;
    }
    if ((s.position_W - camera_W).norm() > config_.close_range_m) continue;
    if (seesTarget(grid, T_W_C, s, map::RayBlocking::kOccupied)) s.open = false;
  }
  if (count < config_.min_pixels) return;
  const Vec3 centre = sum / static_cast<double>(count);
  for (TargetSighting& s : sightings_) {
    if ((s.position_W - centre).norm() > config_.merge_radius_m) continue;
    if (!s.open) return;  // looked at closely before
    const double w = static_cast<double>(count) / static_cast<double>(s.points + count);
    s.position_W += w * (centre - s.position_W);
    s.points += count;
    std::vector<VoxelAddress> merged;
    std::set_union(s.voxels.begin(), s.voxels.end(), voxels.begin(), voxels.end(),
                   std::back_inserter(merged));
    s.voxels = std::move(merged);
    return;
  }
  TargetSighting opened;
  opened.id = static_cast<int>(sightings_.size());
  opened.position_W = centre;
  opened.points = count;
  opened.voxels = std::move(voxels);
  opened.opened_s = t_s;
  sightings_.push_back(std::move(opened));
}

std::optional<SightingViewpoint> TargetSightings::viewpoint(int id, const map::OccupancyGrid& grid,
                                                            const frontier::FrontierMap& frontiers,
                                                            const Vec3& from_W) const {
  if (id < 0 || id >= static_cast<int>(sightings_.size()) || !sightings_[id].open) {
    return std::nullopt;
  }
  const TargetSighting& sighting = sightings_[static_cast<std::size_t>(id)];
  const Vec3 s = sighting.position_W;
  // Pass 0: line of sight through known free space; pass 1: unknown space is transparent.
  for (const map::RayBlocking rule :
       {map::RayBlocking::kOccupiedOrUnknown, map::RayBlocking::kOccupied}) {
    for (const double r : config_.ring_radii_m) {
      std::optional<SightingViewpoint> best;
      double best_distance = std::numeric_limits<double>::infinity();
      for (const double h : config_.height_offsets_m) {
        for (int a = 0; a < config_.num_azimuths; ++a) {
          const double phi = -kPi + 2.0 * kPi * a / config_.num_azimuths;
          const Vec3 q = s + Vec3(r * std::cos(phi), r * std::sin(phi), h);
          const double distance = (q - from_W).norm();
          if (distance >= best_distance) continue;
          if (!frontiers.isAdmissibleViewpoint(grid, q)) continue;
          const double yaw = wrapAngle(phi + kPi);
          const Transform T_W_C = Pose{q, yaw}.toTransform() * T_B_C_;
          if (!seesTarget(grid, T_W_C, sighting, rule)) continue;
          best = SightingViewpoint{id, q, yaw};
          best_distance = distance;
        }
      }
      if (best) return best;
    }
  }
  return std::nullopt;
}

void TargetSightings::postpone(int id, double until_s) {
  if (id >= 0 && id < static_cast<int>(sightings_.size())) {
    sightings_[static_cast<std::size_t>(id)].postponed_until_s = until_s;
  }
}

}  // namespace stem::gain
