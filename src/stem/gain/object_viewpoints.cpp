#include "stem/gain/object_viewpoints.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "stem/core/error.h"
#include "stem/core/pose.h"
#include "stem/map/raycast.h"

namespace stem::gain {
namespace {

void checkObject(const SemanticObject& object, const char* where) {
  if (!object.box_W.isValid() || !std::isfinite(object.priority)) {
    fail(where, ": object ", object.id, " has a non-finite or empty box or a non-finite priority");
  }
}

void checkPose(const Vec3& position_W, double yaw_rad, const char* where) {
  if (!position_W.allFinite() || !std::isfinite(yaw_rad)) {
    fail(where, ": non-finite viewpoint pose (", position_W.transpose(), ", yaw ", yaw_rad, ")");
  }
}

/// Metric extent of an index box on `g`.
AlignedBox metricBox(const GridGeometry& g, const IndexBox& box) {
  return {g.origin() + box.min.cast<double>() * g.resolution(),
          g.origin() + box.max.cast<double>() * g.resolution()};
}

bool insideBox(const AlignedBox& outer, const AlignedBox& inner) {
  return (inner.min.array() >= outer.min.array()).all() &&
         (inner.max.array() <= outer.max.array()).all();
}

}  // namespace

void ObjectViewpointConfig::validate() const {
  constexpr const char* kOwner = "ObjectViewpointConfig";
  checkField(num_rings >= 1 && num_rings <= 10, kOwner, "num_rings", num_rings,
             "must be in [1, 10]");
  checkField(std::isfinite(ring_step_m) && ring_step_m > 0.0, kOwner, "ring_step_m", ring_step_m,
             "must be finite and > 0 m");
  checkField(num_azimuths >= 1 && num_azimuths <= 360, kOwner, "num_azimuths", num_azimuths,
             "must be in [1, 360]");
  checkField(std::isfinite(height_offset_m), kOwner, "height_offset_m", height_offset_m,
             "must be finite");
  checkField(std::isfinite(clearance_m) && clearance_m >= 0.0 && clearance_m <= 5.0, kOwner,
             "clearance_m", clearance_m, "must be in [0, 5] m");
  checkField(std::isfinite(clearance_z_m) && clearance_z_m >= 0.0 && clearance_z_m <= 5.0, kOwner,
             "clearance_z_m", clearance_z_m, "must be in [0, 5] m");
  checkField(std::isfinite(min_height_m), kOwner, "min_height_m", min_height_m, "must be finite");
  checkField(std::isfinite(dedup_distance_m) && dedup_distance_m >= 0.0, kOwner, "dedup_distance_m",
             dedup_distance_m, "must be finite and >= 0 m");
  checkField(std::isfinite(dedup_yaw_rad) && dedup_yaw_rad >= 0.0 && dedup_yaw_rad <= kPi, kOwner,
             "dedup_yaw_rad", dedup_yaw_rad, "must be in [0, pi]");
  checkField(gain_half_extent_m.allFinite() && (gain_half_extent_m.array() > 0.0).all() &&
                 (gain_half_extent_m.array() <= 20.0).all(),
             kOwner, "gain_half_extent_m", gain_half_extent_m.transpose(),
             "each must be in (0, 20] m");
  checkField(std::isfinite(gain_max_distance_m) && gain_max_distance_m > 0.0, kOwner,
             "gain_max_distance_m", gain_max_distance_m, "must be finite and > 0 m");
  checkField(std::isfinite(blocking_diffusion), kOwner, "blocking_diffusion", blocking_diffusion,
             "must be finite");
  checkField(std::isfinite(min_gain), kOwner, "min_gain", min_gain, "must be finite");
  checkField(max_viewpoints_per_object >= 1, kOwner, "max_viewpoints_per_object",
             max_viewpoints_per_object, "must be >= 1");
}

ObjectViewpointPlanner::ObjectViewpointPlanner(const ObjectViewpointConfig& config,
                                               const CameraIntrinsics& camera,
                                               const Transform& T_B_C)
    : config_(config), camera_(camera), T_B_C_(T_B_C) {
  config_.validate();
  camera_.validate();
  if (!T_B_C_.matrix().allFinite())
    fail("ObjectViewpointPlanner: camera mount T_B_C is not finite");
}

Transform ObjectViewpointPlanner::cameraPose(const Vec3& position_W, double yaw_rad) const {
  return Pose{position_W, yaw_rad}.toTransform() * T_B_C_;
}

double ObjectViewpointPlanner::viewingRadius(const SemanticObject& object) const {
  checkObject(object, "ObjectViewpointPlanner::viewingRadius");
  const Vec3 e = object.box_W.size();
  const double shorter = std::min(e.x(), e.y());
  const double longer = std::max(e.x(), e.y());
  const double fill =
      std::max(shorter * camera_.fx / camera_.width, e.z() * camera_.fy / camera_.height);
  return fill + T_B_C_.translation().x() + 0.5 * longer;
}

std::vector<ObjectViewpoint> ObjectViewpointPlanner::candidates(
    const SemanticObject& object) const {
  const double r0 = viewingRadius(object);
  const Vec3 c = object.centroid_W();
  std::vector<ObjectViewpoint> out;
  out.reserve(static_cast<std::size_t>(config_.num_rings * config_.num_azimuths));
  for (int k = 0; k < config_.num_rings; ++k) {
    const double r = r0 + k * config_.ring_step_m;
    for (int a = 0; a < config_.num_azimuths; ++a) {
      const double phi = -kPi + a * (2.0 * kPi / config_.num_azimuths);
      ObjectViewpoint v;
      v.object = object.id;
      v.position_W = c + Vec3(r * std::cos(phi), r * std::sin(phi), config_.height_offset_m);
      v.yaw_rad = wrapAngle(phi + kPi);
      v.candidate = static_cast<int>(out.size());
      out.push_back(v);
    }
  }
  return out;
}

bool ObjectViewpointPlanner::isAdmissible(const map::OccupancyGrid& occupancy,
                                          const SemanticObject& object, const Vec3& position_W,
                                          double yaw_rad) const {
  checkObject(object, "ObjectViewpointPlanner::isAdmissible");
  checkPose(position_W, yaw_rad, "ObjectViewpointPlanner::isAdmissible");
  return admissibleUnchecked(occupancy, object, position_W, yaw_rad);
}

bool ObjectViewpointPlanner::admissibleUnchecked(const map::OccupancyGrid& occupancy,
                                                 const SemanticObject& object,
                                                 const Vec3& position_W, double yaw_rad) const {
  if (position_W.z() < config_.min_height_m) return false;
  if (!occupancy.explorationBox().contains(position_W)) return false;
  const GridGeometry& g = occupancy.geometry();
  if (!g.contains(position_W) || occupancy.isInflatedOccupied(position_W)) return false;
  const int n = static_cast<int>(std::floor(config_.clearance_m / g.resolution() + 1e-9));
  const int nz =
      std::max(1, static_cast<int>(std::floor(config_.clearance_z_m / g.resolution() + 1e-9)));
  const Index3 ci = g.positionToIndex(position_W);
  for (int dx = -n; dx <= n; ++dx) {
    for (int dy = -n; dy <= n; ++dy) {
      for (int dz = -nz; dz <= nz; ++dz) {
        const map::VoxelState s = occupancy.state(Index3(ci + Index3(dx, dy, dz)));
        if (s == map::VoxelState::kUnknown || s == map::VoxelState::kOutside) return false;
      }
    }
  }
  const Transform T_C_W = cameraPose(position_W, yaw_rad).inverse();
  for (const Vec3& corner : object.corners_W()) {
    if (!camera_.project(T_C_W * corner)) return false;
  }
  return true;
}

double ObjectViewpointPlanner::gain(const map::OccupancyGrid& occupancy,
                                    const frontier::FrontierMap& frontiers,
                                    const FrontierDiffusion& diffusion,
                                    const SemanticObject& object, const Vec3& position_W,
                                    double yaw_rad) const {
  checkObject(object, "ObjectViewpointPlanner::gain");
  checkPose(position_W, yaw_rad, "ObjectViewpointPlanner::gain");
  if (occupancy.geometry() != diffusion.geometry()) {
    fail(
        "ObjectViewpointPlanner::gain: the occupancy grid and the diffusion must share their "
        "geometry");
  }
  return gainUnchecked(occupancy, frontiers, diffusion, object, position_W, yaw_rad);
}

double ObjectViewpointPlanner::gainUnchecked(const map::OccupancyGrid& occupancy,
                                             const frontier::FrontierMap& frontiers,
                                             const FrontierDiffusion& diffusion,
                                             const SemanticObject& object, const Vec3& position_W,
                                             double yaw_rad) const {
  const GridGeometry& g = occupancy.geometry();
  const Transform T_W_C = cameraPose(position_W, yaw_rad);
  const Transform T_C_W = T_W_C.inverse();
  const Vec3 camera_W = T_W_C.translation();
  const Vec3 c = object.centroid_W();
  // The voxels from the one containing c - h to the one containing c + h (inclusive), clipped.
  const IndexBox region =
      IndexBox{g.positionToIndex(c - config_.gain_half_extent_m),
               g.positionToIndex(c + config_.gain_half_extent_m) + Index3::Ones()}
          .intersected(g.indexBounds());
  const auto frontierValue = [&](VoxelAddress a) {
    return frontiers.isFrontier(a) ? diffusion.value(a) : 0.0;
  };
  double sum = 0.0;
  for (int x = region.min.x(); x < region.max.x(); ++x) {
    for (int y = region.min.y(); y < region.max.y(); ++y) {
      for (int z = region.min.z(); z < region.max.z(); ++z) {
        const Index3 i(x, y, z);
        const VoxelAddress a = g.indexToAddress(i);
        if (!frontiers.isFrontier(a)) continue;
        const Vec3 v = g.indexToPosition(i);
        if ((v - camera_W).norm() > config_.gain_max_distance_m) continue;
        if (!camera_.project(T_C_W * v)) continue;
        bool blocked = false;
        bool first = true;
        for (map::VoxelRayIterator it(g, v, camera_W); !it.done(); it.next()) {
          if (first) {
            first = false;
            continue;
          }
          const Index3 j = it.index();
          const map::VoxelState s = occupancy.state(j);
          if (s != map::VoxelState::kFree) {  // occupied, unknown or outside the map
            blocked = true;
            break;
          }
          if (frontierValue(g.indexToAddress(j)) > config_.blocking_diffusion) {
            blocked = true;
            break;
          }
        }
        if (!blocked) sum += diffusion.value(a);
      }
    }
  }
  return sum;
}

const std::vector<ObjectViewpoint>& ObjectViewpointPlanner::update(
    std::span<const SemanticObject> objects, const IndexBox& local_box,
    const map::OccupancyGrid& occupancy, const frontier::FrontierMap& frontiers,
    const FrontierDiffusion& diffusion) {
  if (occupancy.geometry() != diffusion.geometry()) {
    fail(
        "ObjectViewpointPlanner::update: the occupancy grid and the diffusion must share their "
        "geometry");
  }
  for (const SemanticObject& object : objects)
    checkObject(object, "ObjectViewpointPlanner::update");
  ObjectViewpointStats stats;
  stats.objects = static_cast<int>(objects.size());

  // Forget the lists of objects that no longer exist.
  std::set<std::int64_t> alive;
  for (const SemanticObject& object : objects) alive.insert(object.id);
  std::erase_if(lists_, [&](const auto& entry) { return alive.count(entry.first) == 0; });

  const IndexBox clipped = local_box.intersected(occupancy.geometry().indexBounds());
  const AlignedBox bound =
      clipped.empty() ? AlignedBox{} : metricBox(occupancy.geometry(), clipped);

  // Steps 1-3 for the objects inside the bound, then step 4 across them in list order.
  std::vector<std::size_t> inside;
  std::vector<std::vector<ObjectViewpoint>> admissible;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    const SemanticObject& object = objects[k];
    if (clipped.empty() || !insideBox(bound, object.box_W)) continue;
    inside.push_back(k);
    std::vector<ObjectViewpoint> list;
    for (const ObjectViewpoint& v : candidates(object)) {
      ++stats.candidates;
      if (admissibleUnchecked(occupancy, object, v.position_W, v.yaw_rad)) list.push_back(v);
    }
    stats.admissible += static_cast<int>(list.size());
    admissible.push_back(std::move(list));
  }
  stats.objects_inside = static_cast<int>(inside.size());
  for (std::size_t a = 0; a < admissible.size(); ++a) {
    for (std::size_t b = a + 1; b < admissible.size(); ++b) {
      const std::size_t before = admissible[b].size();
      std::erase_if(admissible[b], [&](const ObjectViewpoint& vb) {
        return std::any_of(
            admissible[a].begin(), admissible[a].end(), [&](const ObjectViewpoint& va) {
              return (va.position_W - vb.position_W).norm() < config_.dedup_distance_m &&
                     angleDistance(va.yaw_rad, vb.yaw_rad) < config_.dedup_yaw_rad;
            });
      });
      stats.duplicates += static_cast<int>(before - admissible[b].size());
    }
  }

  // Steps 5-6.
  for (std::size_t n = 0; n < inside.size(); ++n) {
    const SemanticObject& object = objects[inside[n]];
    std::vector<ObjectViewpoint> kept;
    for (ObjectViewpoint v : admissible[n]) {
      v.gain = gainUnchecked(occupancy, frontiers, diffusion, object, v.position_W, v.yaw_rad);
      if (v.gain > config_.min_gain) kept.push_back(v);
    }
    std::stable_sort(
        kept.begin(), kept.end(),
        [](const ObjectViewpoint& l, const ObjectViewpoint& r) { return l.gain > r.gain; });
    if (kept.size() > static_cast<std::size_t>(config_.max_viewpoints_per_object)) {
      kept.resize(static_cast<std::size_t>(config_.max_viewpoints_per_object));
    }
    stats.kept += static_cast<int>(kept.size());
    lists_[object.id] = std::move(kept);
  }

  viewpoints_.clear();
  for (const SemanticObject& object : objects) {
    const auto it = lists_.find(object.id);
    if (it != lists_.end())
      viewpoints_.insert(viewpoints_.end(), it->second.begin(), it->second.end());
  }
  stats_ = stats;
  return viewpoints_;
}

}  // namespace stem::gain
