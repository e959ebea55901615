#include "stem/gain/clue_field.h"

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"
#include "stem/map/occupancy_grid.h"

namespace stem::gain {

void BeliefConfig::validate() const {
  constexpr const char* kOwner = "BeliefConfig";
  checkField(std::isfinite(cell_m) && cell_m > 0.0, kOwner, "cell_m", cell_m, "must be > 0 m");
  checkField(std::isfinite(kernel_sigma_m) && kernel_sigma_m > 0.0, kOwner, "kernel_sigma_m",
             kernel_sigma_m, "must be > 0 m");
  checkField(std::isfinite(kernel_radius_m) && kernel_radius_m > 0.0, kOwner, "kernel_radius_m",
             kernel_radius_m, "must be > 0 m");
  checkField(std::isfinite(clue_mass) && clue_mass >= 0.0 && clue_mass < 1.0, kOwner, "clue_mass",
             clue_mass, "must be in [0, 1)");
}

ClueField::ClueField(const BeliefConfig& config, const GridGeometry& geometry, double p_max)
    : config_((config.validate(), config)), geometry_(geometry), p_max_(p_max) {
  checkField(std::isfinite(p_max) && p_max >= 1.0, "ClueField", "p_max", p_max, "must be >= 1");
  voxels_per_cell_ =
      std::max(1, static_cast<int>(std::lround(config_.cell_m / geometry_.resolution())));
  const Index3& dims = geometry_.dims();
  for (int k = 0; k < 3; ++k) {
    cell_dims_[k] = (dims[k] + voxels_per_cell_ - 1) / voxels_per_cell_;
  }
  cell_count_ = static_cast<std::int64_t>(cell_dims_.x()) * cell_dims_.y() * cell_dims_.z();
  surface_class_.assign(static_cast<std::size_t>(cell_count_), 0);
}

namespace {

bool hasOccupiedVoxel(const map::OccupancyGrid& occupancy, const IndexBox& box) {
  for (int x = box.min.x(); x < box.max.x(); ++x) {
    for (int y = box.min.y(); y < box.max.y(); ++y) {
      for (int z = box.min.z(); z < box.max.z(); ++z) {
        if (occupancy.isOccupied(Index3(x, y, z))) return true;
      }
    }
  }
  return false;
}

}  // namespace

Index3 ClueField::cellIndex(const Index3& voxel) const { return voxel / voxels_per_cell_; }

std::int64_t ClueField::cellOf(VoxelAddress a) const {
  const Index3 c = cellIndex(geometry_.addressToIndex(a));
  return (static_cast<std::int64_t>(c.x()) * cell_dims_.y() + c.y()) * cell_dims_.z() + c.z();
}

Vec3 ClueField::cellCenter(std::int64_t cell) const {
  const int z = static_cast<int>(cell % cell_dims_.z());
  cell /= cell_dims_.z();
  const int y = static_cast<int>(cell % cell_dims_.y());
  const int x = static_cast<int>(cell / cell_dims_.y());
  const Vec3 lo = geometry_.origin() +
                  Index3(x, y, z).cast<double>() * voxels_per_cell_ * geometry_.resolution();
  return lo + Vec3::Constant(0.5 * voxels_per_cell_ * geometry_.resolution());
}

void ClueField::update(const map::PriorityGrid& priorities, const map::OccupancyGrid& occupancy,
                       const IndexBox& changed) {
  for (const GridGeometry* g : {&priorities.geometry(), &occupancy.geometry()}) {
    if (*g != geometry_) {
      fail("ClueField::update: the ", g == &priorities.geometry() ? "priority" : "occupancy",
           " grid's geometry differs from the clue field's");
    }
  }
  const IndexBox box = changed.intersected(geometry_.indexBounds());
  if (box.empty()) return;
  const int background_before = backgroundPriority();
  const Index3 c_min = cellIndex(box.min);
  const Index3 c_max = cellIndex(box.max - Index3::Ones());
  for (int cx = c_min.x(); cx <= c_max.x(); ++cx) {
    for (int cy = c_min.y(); cy <= c_max.y(); ++cy) {
      for (int cz = c_min.z(); cz <= c_max.z(); ++cz) {
        const Index3 lo = Index3(cx, cy, cz) * voxels_per_cell_;
        const IndexBox cell_box = IndexBox{lo, lo + Index3::Constant(voxels_per_cell_)}.intersected(
            geometry_.indexBounds());
        const std::int64_t id =
            (static_cast<std::int64_t>(cx) * cell_dims_.y() + cy) * cell_dims_.z() + cz;
        float best = 0.0f;
        priorities.forEachObserved(cell_box,
                                   [&](const Index3&, float p) { best = std::max(best, p); });
        // The class this cell counts at in the background histogram.
        int surface_class = 0;
        if (best > 1.0f) {
          surface_class = static_cast<int>(std::lround(best));
        } else if (best > 0.0f || hasOccupiedVoxel(occupancy, cell_box)) {
          surface_class = 1;
        }
        std::uint8_t& counted = surface_class_[static_cast<std::size_t>(id)];
        if (counted != surface_class) {
          if (counted != 0 && --histogram_[counted] == 0) histogram_.erase(counted);
          if (surface_class != 0) ++histogram_[surface_class];
          counted = static_cast<std::uint8_t>(surface_class);
        }

        const auto it = clues_.find(id);
        if (it != clues_.end()) {
          if (it->second.priority == best) continue;
          clues_.erase(it);
          ++version_;
        }
        if (best <= 1.0f) continue;  // unrelated labels and unobserved cells are no clues
        clues_[id] = Clue{cellCenter(id), best};
        ++version_;
      }
    }
  }
  if (backgroundPriority() != background_before) ++version_;
}

int ClueField::backgroundPriority() const {
  int mode = 1, count = 0;
  for (const auto& [priority, n] : histogram_) {
    if (n > count) mode = priority, count = n;  // ties: the lower priority
  }
  return mode;
}

namespace {

/// rel(p) against the background priority `ref` (< p_max), in [0, 1].
double relativeTo(double priority, double ref, double p_max) {
  return std::clamp((priority - ref) / (p_max - ref), 0.0, 1.0);
}

}  // namespace

double ClueField::relatednessOf(double priority) const {
  const double ref = std::min<double>(backgroundPriority(), p_max_);
  return p_max_ <= ref ? 0.0 : relativeTo(priority, ref, p_max_);
}

double ClueField::maxRelatedness() const {
  // rel is non-decreasing in the priority: the highest clue priority gives the largest rel.
  float highest = 0.0f;
  for (const auto& [id, clue] : clues_) highest = std::max(highest, clue.priority);
  return clues_.empty() ? 0.0 : relatednessOf(highest);
}

double ClueField::relatedness(const Vec3& p_W) const {
  const double r2 = config_.kernel_radius_m * config_.kernel_radius_m;
  const double inv_two_sigma2 = 1.0 / (2.0 * config_.kernel_sigma_m * config_.kernel_sigma_m);
  const double ref = std::min<double>(backgroundPriority(), p_max_);
  if (p_max_ <= ref) return 0.0;
  double best = 0.0;
  for (const auto& [id, clue] : clues_) {
    const double rel = relativeTo(clue.priority, ref, p_max_);
    if (rel <= best) continue;
    const double d2 = (clue.center_W - p_W).squaredNorm();
    if (d2 > r2) continue;
    best = std::max(best, rel * std::exp(-d2 * inv_two_sigma2));
  }
  return best;
}

}  // namespace stem::gain
