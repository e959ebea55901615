#include "stem/map/priority_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "stem/core/error.h"
#include "stem/map/occupancy_grid.h"

namespace stem::map {

void PriorityConfig::validate() const {
  constexpr const char* kOwner = "PriorityConfig";
  checkField(std::isfinite(alpha) && alpha > 0 && alpha <= 1, kOwner, "alpha", alpha,
             "must be in (0, 1]");
  checkField(std::isfinite(p_max) && p_max >= 1 && p_max <= 255, kOwner, "p_max", p_max,
             "must be in [1, 255]");
}

PriorityConfig PriorityConfig::stemOriginal() {
  PriorityConfig config;
  config.alpha = 0.9;
  config.p_max = 8.0;
  config.only_occupied = true;
  config.one_update_per_voxel = false;
  config.first_observation_from_zero = true;
  return config;
}

float PrioritySection::at(const Index3& i) const {
  STEM_ASSERT(box.contains(i), "index outside the priority section");
  const Index3 d = box.max - box.min;
  const Index3 r = i - box.min;
  return values[(static_cast<std::size_t>(r.x()) * d.y() + r.y()) * d.z() + r.z()];
}

PriorityGrid::PriorityGrid(const PriorityConfig& config, const GridGeometry& geometry)
    : config_(config), geometry_(geometry) {
  config_.validate();
  values_.assign(geometry_.numVoxels(), kNoPriority);
}

void PriorityGrid::update(VoxelAddress a, float p_w) {
  float& p = values_.ref(a);
  const auto alpha = static_cast<float>(config_.alpha);
  if (p == kNoPriority) {
    ++num_observed_;
    p = config_.first_observation_from_zero ? alpha * p_w : p_w;
  } else {
    p = (1.0f - alpha) * p + alpha * p_w;
  }
  // alpha * p_w >= 0.9 > 0 keeps observed voxels distinct from kNoPriority; guard tiny alphas.
  if (p == kNoPriority) p = std::numeric_limits<float>::min();
}

IndexBox PriorityGrid::integrate(const PriorityCloud& cloud, const OccupancyGrid& occupancy,
                                 OccupancyRule rule) {
  const GridGeometry& og = occupancy.geometry();
  if (og != geometry_) {
    fail("PriorityGrid::integrate: the occupancy grid geometry (", og.dims().transpose(),
         " voxels of ", og.resolution(), " m) differs from the priority grid (",
         geometry_.dims().transpose(), " voxels of ", geometry_.resolution(), " m)");
  }
  stats_ = PriorityUpdateStats{};
  stats_.points = static_cast<std::int64_t>(cloud.size());
  const auto p_max = static_cast<float>(config_.p_max);
  scratch_.clear();
  IndexBox box;
  for (const PriorityPoint& point : cloud) {
    if (!point.p_W.allFinite() || !(point.priority >= 1.0f)) {
      ++stats_.points_invalid;
      continue;
    }
    const Index3 i = geometry_.positionToIndex(point.p_W);
    if (!geometry_.contains(i)) {
      ++stats_.points_outside;
      continue;
    }
    const VoxelAddress a = geometry_.indexToAddress(i);
    if (rule == OccupancyRule::kFromConfig && config_.only_occupied && !occupancy.isOccupiedAt(a)) {
      ++stats_.points_not_occupied;
      continue;
    }
    box.extend(i);
    const float p_w = std::min(point.priority, p_max);
    if (config_.one_update_per_voxel) {
      scratch_.emplace_back(a, p_w);
    } else {
      update(a, p_w);
      ++stats_.voxels_updated;  // counts updates in this mode
    }
  }
  if (config_.one_update_per_voxel) {
    // Stable sort keeps the summation order deterministic for equal addresses.
    std::stable_sort(scratch_.begin(), scratch_.end(),
                     [](const auto& l, const auto& r) { return l.first < r.first; });
    for (std::size_t k = 0; k < scratch_.size();) {
      std::size_t end = k;
      double sum = 0.0;
      while (end < scratch_.size() && scratch_[end].first == scratch_[k].first) {
        sum += scratch_[end].second;
        ++end;
      }
      update(scratch_[k].first, static_cast<float>(sum / static_cast<double>(end - k)));
      ++stats_.voxels_updated;
      k = end;
    }
  }
  return box;
}

IndexBox PriorityGrid::localBox(const Vec3& center_W, const Vec3& half_extent_m) const {
  if (!center_W.allFinite()) {
    fail("PriorityGrid::localBox: centre (", center_W.transpose(), ") must be finite");
  }
  if (!half_extent_m.allFinite() || (half_extent_m.array() < 0).any()) {
    fail("PriorityGrid::localBox: half extent (", half_extent_m.transpose(),
         ") must be finite and >= 0 m");
  }
  return geometry_.indexBoxOf(AlignedBox{center_W - half_extent_m, center_W + half_extent_m});
}

PrioritySection PriorityGrid::localSection(const Vec3& center_W, const Vec3& half_extent_m) const {
  PrioritySection section;
  section.box = localBox(center_W, half_extent_m);
  if (section.box.empty()) return section;
  section.values.reserve(static_cast<std::size_t>(section.box.volume()));
  const IndexBox& b = section.box;
  for (int x = b.min.x(); x < b.max.x(); ++x) {
    for (int y = b.min.y(); y < b.max.y(); ++y) {
      const VoxelAddress base = geometry_.indexToAddress(Index3(x, y, 0));
      for (int z = b.min.z(); z < b.max.z(); ++z) section.values.push_back(values_.get(base + z));
    }
  }
  return section;
}

void PriorityGrid::setPriority(const Index3& i, float priority) {
  if (!geometry_.contains(i)) {
    fail("PriorityGrid::setPriority: index (", i.transpose(), ") is outside the map");
  }
  if (priority != kNoPriority && !(priority >= 1.0f && priority <= config_.p_max)) {
    fail("PriorityGrid::setPriority: priority ", priority, " must be 0 (none) or in [1, ",
         config_.p_max, "]");
  }
  float& p = values_.ref(geometry_.indexToAddress(i));
  num_observed_ += (priority != kNoPriority ? 1 : 0) - (p != kNoPriority ? 1 : 0);
  p = priority;
}

}  // namespace stem::map
