#include "stem/gain/frontier_diffusion.h"

#include <algorithm>
#include <cmath>

#include "stem/map/priority_grid.h"

namespace stem::gain {

std::string_view toString(DiffusionMode mode) {
  switch (mode) {
    case DiffusionMode::kPaper:
      return "paper";
    case DiffusionMode::kStemOriginal:
      return "stem_original";
  }
  return "?";
}

DiffusionMode parseDiffusionMode(std::string_view name, std::string_view where) {
  if (name == "paper") return DiffusionMode::kPaper;
  if (name == "stem_original") return DiffusionMode::kStemOriginal;
  fail(where, " = '", name, "': accepted values are paper, stem_original");
}

void DiffusionConfig::validate() const {
  constexpr const char* kOwner = "DiffusionConfig";
  checkField(std::isfinite(sigma_voxels) && sigma_voxels > 0.0, kOwner, "sigma_voxels",
             sigma_voxels, "must be finite and > 0 [voxels]");
  checkField(window >= 1 && window <= 31 && window % 2 == 1, kOwner, "window", window,
             "must be odd and in [1, 31] [voxels]");
  checkField(std::isfinite(p_max) && p_max >= 1.0, kOwner, "p_max", p_max,
             "must be finite and >= 1");
  for (int axis = 0; axis < 3; ++axis) {
    const double h = local_half_extent_m[axis];
    checkField(std::isfinite(h) && h >= 0.0, kOwner, "local_half_extent_m", h,
               "every component must be finite and >= 0 [m]");
  }
  checkField(std::isfinite(change_tolerance) && change_tolerance >= 0.0, kOwner, "change_tolerance",
             change_tolerance, "must be finite and >= 0");
}

FrontierDiffusion::FrontierDiffusion(const DiffusionConfig& config, const GridGeometry& geometry)
    : config_(config), geometry_(geometry) {
  config_.validate();
  values_.assign(geometry_.numVoxels(), 0.0f);
  const int h = config_.halfWindow();
  const Index3& dims = geometry_.dims();
  for (int dx = -h; dx <= h; ++dx) {
    for (int dy = -h; dy <= h; ++dy) {
      for (int dz = -h; dz <= h; ++dz) {
        const Index3 d(dx, dy, dz);
        offsets_.push_back(d);
        address_offsets_.push_back((static_cast<VoxelAddress>(dx) * dims.y() + dy) * dims.z() + dz);
        weights_.push_back(weight(d));
      }
    }
  }
}

double FrontierDiffusion::weight(const Index3& offset) const {
  const int h = config_.halfWindow();
  if ((offset.array().abs() > h).any()) return 0.0;
  const double r2 = static_cast<double>(offset.squaredNorm());
  return std::exp(-r2 / (2.0 * config_.sigma_voxels * config_.sigma_voxels));
}

double FrontierDiffusion::convolve(const map::PriorityGrid& priorities, const Index3& i) const {
  const int h = config_.halfWindow();
  double num = 0.0;
  double den = 0.0;
  const Index3& dims = geometry_.dims();
  const bool interior = (i.array() >= h).all() && (i.array() < dims.array() - h).all();
  if (interior) {
    const VoxelAddress center = geometry_.indexToAddress(i);
    for (std::size_t k = 0; k < weights_.size(); ++k) {
      const float p = priorities.priorityAt(center + address_offsets_[k]);
      if (p == map::PriorityGrid::kNoPriority) continue;
      num += weights_[k] * static_cast<double>(p);
      den += weights_[k];
    }
  } else {
    for (std::size_t k = 0; k < weights_.size(); ++k) {
      const Index3 n = i + offsets_[k];
      if (!geometry_.contains(n)) continue;
      const float p = priorities.priorityAt(geometry_.indexToAddress(n));
      if (p == map::PriorityGrid::kNoPriority) continue;
      num += weights_[k] * static_cast<double>(p);
      den += weights_[k];
    }
  }
  if (den <= 0.0) return kMinValue;
  return std::clamp(num / den, kMinValue, config_.p_max);
}

double FrontierDiffusion::convolveOriginal(const map::PriorityGrid& priorities,
                                           const Index3& i) const {
  double num = 0.0;
  double den = 0.0;
  for (std::size_t k = 0; k < weights_.size(); ++k) {
    if (offsets_[k].isZero()) continue;
    const Index3 n = i + offsets_[k];
    if (!geometry_.contains(n)) continue;
    const VoxelAddress a = geometry_.indexToAddress(n);
    const double input = std::max(static_cast<double>(priorities.priorityAt(a)), rawAt(a));
    if (input < kMinValue) continue;
    num += weights_[k] * input;
    den += weights_[k];
  }
  if (den <= 0.0) return kMinValue;
  return std::min(num / den, config_.p_max);
}

void FrontierDiffusion::diffuse(const map::PriorityGrid& priorities,
                                std::span<const VoxelAddress> voxels,
                                std::vector<VoxelAddress>* changed) {
  const GridGeometry& pg = priorities.geometry();
  if (pg != geometry_) {
    fail("FrontierDiffusion::diffuse: the priority grid's geometry differs from the diffusion's");
  }
  stats_ = {};
  const VoxelAddress n = geometry_.numVoxels();
  if (config_.mode == DiffusionMode::kStemOriginal) {
    diffuseOriginal(priorities, voxels, changed);
    return;
  }
  for (const VoxelAddress a : voxels) {
    if (a < 0 || a >= n) {
      fail("FrontierDiffusion::diffuse: voxel address ", a, " outside the grid [0, ", n, ")");
    }
    const Index3 i = geometry_.addressToIndex(a);
    const double d = convolve(priorities, i);
    ++stats_.voxels_processed;
    if (d == kMinValue) ++stats_.voxels_without_input;
    const double old = value(a);
    const bool unset = values_.get(a) == 0.0f;
    if (std::abs(d - old) > config_.change_tolerance || (unset && d != kMinValue)) {
      values_.ref(a) = static_cast<float>(d);
      ++stats_.voxels_changed;
      if (changed != nullptr) changed->push_back(a);
    } else if (unset) {
      values_.ref(a) = static_cast<float>(kMinValue);
    }
  }
}

void FrontierDiffusion::diffuseOriginal(const map::PriorityGrid& priorities,
                                        std::span<const VoxelAddress> voxels,
                                        std::vector<VoxelAddress>* changed) {
  const VoxelAddress n = geometry_.numVoxels();
  order_.assign(voxels.begin(), voxels.end());
  std::sort(order_.begin(), order_.end());  // the original's raster order (x, then y, then z)
  order_.erase(std::unique(order_.begin(), order_.end()), order_.end());
  for (const VoxelAddress a : order_) {
    if (a < 0 || a >= n) {
      fail("FrontierDiffusion::diffuse: voxel address ", a, " outside the grid [0, ", n, ")");
    }
    const double conv = convolveOriginal(priorities, geometry_.addressToIndex(a));
    ++stats_.voxels_processed;
    if (conv == kMinValue) ++stats_.voxels_without_input;
    const double old = rawAt(a);
    const double d = 0.9 * conv + 0.1 * old;
    if (std::abs(d - old) > config_.change_tolerance) {
      values_.ref(a) = static_cast<float>(d);
      ++stats_.voxels_changed;
      if (changed != nullptr) changed->push_back(a);
    }
  }
}

void FrontierDiffusion::reset(VoxelAddress a) {
  if (a < 0 || a >= geometry_.numVoxels()) {
    fail("FrontierDiffusion::reset: voxel address ", a, " outside the grid [0, ",
         geometry_.numVoxels(), ")");
  }
  if (values_.get(a) != 0.0f) values_.ref(a) = 0.0f;  // no page for a voxel never processed
}

IndexBox FrontierDiffusion::localBox(const Vec3& center_W) const {
  if (!center_W.allFinite()) fail("FrontierDiffusion::localBox: non-finite centre");
  const Vec3& h = config_.local_half_extent_m;
  const IndexBox box = geometry_.indexBoxOf(AlignedBox{center_W - h, center_W + h});
  return box.intersected(geometry_.indexBounds());
}

}  // namespace stem::gain
