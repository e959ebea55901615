#include "stem/frontier/frontier_map.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

#include "stem/core/error.h"

namespace stem::frontier {

namespace {

constexpr const char* kOwner = "FrontierConfig";

}  // namespace

std::string_view toString(YawRule rule) {
  switch (rule) {
    case YawRule::kCoverageSearch:
      return "coverage_search";
    case YawRule::kMeanBearing:
      return "mean_bearing";
  }
  return "unknown";
}

YawRule parseYawRule(std::string_view name, std::string_view where) {
  if (name == "coverage_search") return YawRule::kCoverageSearch;
  if (name == "mean_bearing") return YawRule::kMeanBearing;
  fail(where, " = ", name, ": must be one of coverage_search, mean_bearing");
}

std::string_view toString(FrontierUpdate rule) {
  switch (rule) {
    case FrontierUpdate::kLocal:
      return "local";
    case FrontierUpdate::kExact:
      return "exact";
  }
  return "unknown";
}

FrontierUpdate parseFrontierUpdate(std::string_view name, std::string_view where) {
  if (name == "local") return FrontierUpdate::kLocal;
  if (name == "exact") return FrontierUpdate::kExact;
  fail(where, " = ", name, ": must be one of local, exact");
}

void FrontierConfig::validate() const {
  checkField(min_cluster_size >= 0, kOwner, "min_cluster_size", min_cluster_size, "must be >= 0");
  checkField(std::isfinite(min_height_m), kOwner, "min_height_m", min_height_m, "must be finite");
  checkField(std::isfinite(split_threshold_m) && split_threshold_m > 0, kOwner, "split_threshold_m",
             split_threshold_m, "must be finite and > 0 m");
  checkField(std::isfinite(downsample_leaf_m) && downsample_leaf_m > 0, kOwner, "downsample_leaf_m",
             downsample_leaf_m, "must be finite and > 0 m");
  checkField(std::isfinite(viewpoint_min_radius_m) && viewpoint_min_radius_m >= 0, kOwner,
             "viewpoint_min_radius_m", viewpoint_min_radius_m, "must be finite and >= 0 m");
  checkField(
      std::isfinite(viewpoint_max_radius_m) && viewpoint_max_radius_m >= viewpoint_min_radius_m,
      kOwner, "viewpoint_max_radius_m", viewpoint_max_radius_m,
      "must be finite and >= viewpoint_min_radius_m");
  checkField(viewpoint_radius_steps >= 0 && viewpoint_radius_steps <= 100, kOwner,
             "viewpoint_radius_steps", viewpoint_radius_steps, "must be in [0, 100]");
  checkField(std::isfinite(viewpoint_angle_step_rad) && viewpoint_angle_step_rad > 1e-3 &&
                 viewpoint_angle_step_rad <= 2 * kPi,
             kOwner, "viewpoint_angle_step_rad", viewpoint_angle_step_rad,
             "must be in [0.001, 2 pi] rad");
  checkField(std::isfinite(viewpoint_clearance_m) && viewpoint_clearance_m >= 0, kOwner,
             "viewpoint_clearance_m", viewpoint_clearance_m, "must be finite and >= 0 m");
  checkField(std::isfinite(viewpoint_clearance_z_m) && viewpoint_clearance_z_m >= 0, kOwner,
             "viewpoint_clearance_z_m", viewpoint_clearance_z_m, "must be finite and >= 0 m");
  checkField(std::isfinite(viewpoint_height_search_m) && viewpoint_height_search_m >= 0 &&
                 viewpoint_height_search_m <= 2.0,
             kOwner, "viewpoint_height_search_m", viewpoint_height_search_m, "must be in [0, 2] m");
  checkField(min_coverage >= 1, kOwner, "min_coverage", min_coverage, "must be >= 1 cell");
  checkField(max_viewpoints_per_cluster >= 1, kOwner, "max_viewpoints_per_cluster",
             max_viewpoints_per_cluster, "must be >= 1");
  checkField(std::isfinite(yaw_search_step_rad) && yaw_search_step_rad > 1e-3 &&
                 yaw_search_step_rad <= kPi,
             kOwner, "yaw_search_step_rad", yaw_search_step_rad, "must be in [0.001, pi] rad");
  camera.validate();
}

FrontierConfig FrontierConfig::fuel() {
  FrontierConfig c;
  c.min_cluster_size = 101;
  c.min_height_m = 0.4;
  c.split_threshold_m = 2.0;
  c.downsample = true;
  c.downsample_leaf_m = 0.3;
  c.viewpoint_min_radius_m = 1.5;
  c.viewpoint_max_radius_m = 2.5;
  c.viewpoint_radius_steps = 3;
  c.viewpoint_clearance_m = 0.21;
  c.min_coverage = 16;
  c.yaw_rule = YawRule::kMeanBearing;
  c.camera.fx = 387.229;
  c.camera.fy = 387.229;
  c.camera.cx = 321.046;
  c.camera.cy = 243.449;
  c.camera.width = 640;
  c.camera.height = 480;
  c.camera.max_range_m = 4.5;
  return c;
}

// ---------------------------------------------------------------------------------------------
// Free functions

bool isFrontierVoxel(const map::OccupancyGrid& grid, const Index3& i, double min_height_m) {
  const GridGeometry& g = grid.geometry();
  if (!g.contains(i) || !grid.inExplorationBox(i)) return false;
  if (g.indexToPosition(i).z() < min_height_m) return false;
  if (grid.state(i) != map::VoxelState::kFree) return false;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      Index3 n = i;
      n[axis] += sign;
      if (grid.state(n) == map::VoxelState::kUnknown) return true;
    }
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// FrontierMap

FrontierMap::FrontierMap(const FrontierConfig& config, const map::OccupancyGrid& grid)
    : config_(config), geometry_(grid.geometry()) {
  config_.validate();
  const double r = geometry_.resolution();
  const int k_min =
      static_cast<int>(std::ceil((config_.min_height_m - geometry_.origin().z()) / r - 0.5 - 1e-9));
  frontier_box_ = grid.explorationIndexBox();
  frontier_box_.min.z() = std::max(frontier_box_.min.z(), k_min);
  owner_.assign(geometry_.numVoxels(), -1);
  absorb_margin_voxels_ = static_cast<int>(std::ceil(config_.split_threshold_m / r - 1e-9));
}

bool FrontierMap::frontierAt(const map::OccupancyGrid& grid, VoxelAddress a,
                             const Index3& i) const {
  if (!frontier_box_.contains(i)) return false;
  if (grid.stateAt(a) != map::VoxelState::kFree) return false;
  const Index3& dims = geometry_.dims();
  const VoxelAddress sz = 1;
  const VoxelAddress sy = dims.z();
  const VoxelAddress sx = static_cast<VoxelAddress>(dims.y()) * dims.z();
  if (i.x() > 0 && grid.stateAt(a - sx) == map::VoxelState::kUnknown) return true;
  if (i.x() + 1 < dims.x() && grid.stateAt(a + sx) == map::VoxelState::kUnknown) return true;
  if (i.y() > 0 && grid.stateAt(a - sy) == map::VoxelState::kUnknown) return true;
  if (i.y() + 1 < dims.y() && grid.stateAt(a + sy) == map::VoxelState::kUnknown) return true;
  if (i.z() > 0 && grid.stateAt(a - sz) == map::VoxelState::kUnknown) return true;
  if (i.z() + 1 < dims.z() && grid.stateAt(a + sz) == map::VoxelState::kUnknown) return true;
  return false;
}

int FrontierMap::allocateSlot() {
  if (!free_slots_.empty()) {
    const int slot = free_slots_.back();
    free_slots_.pop_back();
    return slot;
  }
  components_.emplace_back();
  return static_cast<int>(components_.size()) - 1;
}

void FrontierMap::dissolve(int slot) {
  Component& c = components_[static_cast<std::size_t>(slot)];
  STEM_ASSERT(c.alive, "dissolving a dead component");
  for (VoxelAddress v : c.voxels) {
    owner_.ref(v) = -1;
    seeds_.push_back(v);
  }
  num_frontier_voxels_ -= static_cast<std::int64_t>(c.voxels.size());
  for (ClusterId id : c.clusters) {
    auto it = std::lower_bound(clusters_.begin(), clusters_.end(), id,
                               [](const FrontierCluster& k, ClusterId x) { return k.id < x; });
    STEM_ASSERT(it != clusters_.end() && it->id == id, "cluster of a component missing");
    retired_.push_back(std::move(*it));  // revived if re-growth produces the same voxels
    clusters_.erase(it);
  }
  ++stats_.dissolved_components;
  c.alive = false;
  c.voxels.clear();
  c.clusters.clear();
  c.box = IndexBox{};
  free_slots_.push_back(slot);
}

void FrontierMap::update(const map::OccupancyGrid& grid, const IndexBox& update_box) {
  if (grid.geometry() != geometry_) {
    fail(
        "FrontierMap::update: the occupancy grid's geometry differs from the one the frontier map "
        "was built for");
  }
  added_.clear();
  removed_.clear();
  stats_ = FrontierUpdateStats{};
  seeds_.clear();
  if (update_box.empty()) return;
  const IndexBox region = update_box.inflated(1).intersected(frontier_box_);
  if (region.empty()) return;
  absorb_box_ = region.inflated(absorb_margin_voxels_);

  // 1. Invalidate components with a voxel in the region that is no longer a frontier voxel (only
  // voxels in the region can have changed).
  for (std::size_t slot = 0; slot < components_.size(); ++slot) {
    Component& c = components_[slot];
    if (!c.alive || c.box.intersected(region).empty()) continue;
    for (VoxelAddress v : c.voxels) {
      const Index3 i = geometry_.addressToIndex(v);
      if (region.contains(i) && !frontierAt(grid, v, i)) {
        dissolve(static_cast<int>(slot));
        break;
      }
    }
  }

  // 2. Seed new components from unassigned frontier voxels of the region, then from the still
  // frontier voxels of dissolved components (grow() may dissolve more and append to seeds_).
  for (int x = region.min.x(); x < region.max.x(); ++x) {
    for (int y = region.min.y(); y < region.max.y(); ++y) {
      Index3 i(x, y, region.min.z());
      VoxelAddress a = geometry_.indexToAddress(i);
      for (int z = region.min.z(); z < region.max.z(); ++z, ++a) {
        i.z() = z;
        ++stats_.scanned_voxels;
        if (owner_.get(a) == -1 && frontierAt(grid, a, i)) grow(grid, a);
      }
    }
  }
  for (std::size_t k = 0; k < seeds_.size(); ++k) {
    const VoxelAddress a = seeds_[k];
    if (owner_.get(a) != -1) continue;
    if (frontierAt(grid, a, geometry_.addressToIndex(a))) grow(grid, a);
  }
  seeds_.clear();
  for (const FrontierCluster& k : retired_) removed_.push_back(k.id);
  retired_.clear();

  std::sort(added_.begin(), added_.end());
  // A cluster can be added and removed in one update only if a component grown in this update is
  // dissolved later in it, which maximal growth excludes; keep the lists disjoint regardless.
  std::sort(removed_.begin(), removed_.end());
  stats_.clusters_added = static_cast<int>(added_.size());
  stats_.clusters_removed = static_cast<int>(removed_.size());
}

void FrontierMap::grow(const map::OccupancyGrid& grid, VoxelAddress seed) {
  const int slot = allocateSlot();
  {
    Component& c = components_[static_cast<std::size_t>(slot)];
    c.id = next_component_id_++;
    c.alive = true;
    c.box = IndexBox{};
    c.voxels.clear();
    c.clusters.clear();
  }
  ++stats_.new_components;
  queue_.clear();
  owner_.ref(seed) = slot;
  queue_.push_back(seed);
  IndexBox box;
  for (std::size_t head = 0; head < queue_.size(); ++head) {
    const Index3 i = geometry_.addressToIndex(queue_[head]);
    box.extend(i);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Index3 n(i.x() + dx, i.y() + dy, i.z() + dz);
          if (!frontier_box_.contains(n)) continue;
          const VoxelAddress na = geometry_.indexToAddress(n);
          const std::int32_t owner = owner_.get(na);
          if (owner == slot) continue;
          // kLocal: components away from the update stay as they are.
          if (owner >= 0 && config_.update == FrontierUpdate::kLocal &&
              components_[static_cast<std::size_t>(owner)].box.intersected(absorb_box_).empty())
            continue;
          if (!frontierAt(grid, na, n)) continue;
          // A frontier voxel of another component touches this one: dissolve that component and
          // absorb its voxels (kExact: always, so components stay maximal).
          if (owner >= 0) dissolve(owner);
          owner_.ref(na) = slot;
          queue_.push_back(na);
        }
      }
    }
  }
  std::sort(queue_.begin(), queue_.end());
  Component& c = components_[static_cast<std::size_t>(slot)];
  c.voxels = queue_;
  c.box = box;
  num_frontier_voxels_ += static_cast<std::int64_t>(c.voxels.size());
  stats_.grown_voxels += static_cast<std::int64_t>(c.voxels.size());
  if (static_cast<int>(c.voxels.size()) >= std::max(config_.min_cluster_size, 1)) {
    buildClusters(grid, slot);
  }
}

void FrontierMap::buildClusters(const map::OccupancyGrid& grid, int slot) {
  std::vector<ClusterId> ids;
  const Component& c = components_[static_cast<std::size_t>(slot)];
  splitInto(grid, c.voxels, c.id, ids, 0);
  if (config_.update == FrontierUpdate::kExact || ids.size() == 1) {
    components_[static_cast<std::size_t>(slot)].clusters = std::move(ids);
    return;
  }
  // kLocal: every piece becomes a component of its own, so a change removes only that piece (the
  // first piece keeps the slot). The pieces partition the component's voxels.
  for (std::size_t k = 0; k < ids.size(); ++k) {
    FrontierCluster* piece = findMutable(ids[k]);
    STEM_ASSERT(piece != nullptr, "split piece missing");
    const int piece_slot = k == 0 ? slot : allocateSlot();
    Component& pc = components_[static_cast<std::size_t>(piece_slot)];
    if (k > 0) {
      pc.id = next_component_id_++;
      pc.alive = true;
      ++stats_.new_components;
      for (VoxelAddress v : piece->voxels) owner_.ref(v) = piece_slot;
    }
    pc.voxels = piece->voxels;
    pc.box = piece->index_box;
    pc.clusters.assign(1, ids[k]);
    piece->component = pc.id;
  }
}

FrontierCluster FrontierMap::makeCluster(std::vector<VoxelAddress> voxels) const {
  FrontierCluster k;
  Vec3 sum = Vec3::Zero();
  for (VoxelAddress v : voxels) {
    const Index3 i = geometry_.addressToIndex(v);
    k.index_box.extend(i);
    sum += geometry_.indexToPosition(i);
  }
  k.centroid_W = sum / static_cast<double>(std::max<std::size_t>(voxels.size(), 1));
  const double r = geometry_.resolution();
  k.box_W.min = geometry_.origin() + k.index_box.min.cast<double>() * r;
  k.box_W.max = geometry_.origin() + k.index_box.max.cast<double>() * r;
  k.coverage_cells = config_.downsample ? downsampled(voxels) : voxels;
  k.voxels = std::move(voxels);
  return k;
}

std::vector<VoxelAddress> FrontierMap::downsampled(std::span<const VoxelAddress> voxels) const {
  struct Entry {
    std::array<std::int64_t, 3> bin;
    VoxelAddress address;
  };
  std::vector<Entry> entries;
  entries.reserve(voxels.size());
  const double inv_leaf = 1.0 / config_.downsample_leaf_m;
  for (VoxelAddress v : voxels) {
    const Vec3 p = geometry_.indexToPosition(geometry_.addressToIndex(v));
    entries.push_back({{static_cast<std::int64_t>(std::floor(p.x() * inv_leaf)),
                        static_cast<std::int64_t>(std::floor(p.y() * inv_leaf)),
                        static_cast<std::int64_t>(std::floor(p.z() * inv_leaf))},
                       v});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.bin, a.address) < std::tie(b.bin, b.address);
  });
  std::vector<VoxelAddress> out;
  for (std::size_t begin = 0; begin < entries.size();) {
    std::size_t end = begin;
    Vec3 sum = Vec3::Zero();
    while (end < entries.size() && entries[end].bin == entries[begin].bin) {
      sum += geometry_.indexToPosition(geometry_.addressToIndex(entries[end].address));
      ++end;
    }
    const Vec3 mean = sum / static_cast<double>(end - begin);
    VoxelAddress best = entries[begin].address;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = begin; k < end; ++k) {
      const double d =
          (geometry_.indexToPosition(geometry_.addressToIndex(entries[k].address)) - mean)
              .squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = entries[k].address;
      }
    }
    out.push_back(best);
    begin = end;
  }
  std::sort(out.begin(), out.end());
  return out;
}

void FrontierMap::splitInto(const map::OccupancyGrid& grid, std::vector<VoxelAddress> voxels,
                            std::int64_t component, std::vector<ClusterId>& ids, int depth) {
  FrontierCluster k = makeCluster(std::move(voxels));
  const Vec2 m = k.centroid_W.head<2>();
  const double limit2 = config_.split_threshold_m * config_.split_threshold_m;
  bool too_large = false;
  for (VoxelAddress v : k.coverage_cells) {
    const Vec3 p = geometry_.indexToPosition(geometry_.addressToIndex(v));
    if ((p.head<2>() - m).squaredNorm() > limit2) {
      too_large = true;
      break;
    }
  }
  if (too_large && depth < 64 && k.voxels.size() >= 2) {
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (VoxelAddress v : k.coverage_cells) {
      const Vec2 d = geometry_.indexToPosition(geometry_.addressToIndex(v)).head<2>() - m;
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(k.coverage_cells.size());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(cov);
    const Vec2 axis = solver.eigenvectors().col(1);  // largest eigenvalue (ascending order)
    std::vector<VoxelAddress> part1, part2;
    for (VoxelAddress v : k.voxels) {
      const Vec2 d = geometry_.indexToPosition(geometry_.addressToIndex(v)).head<2>() - m;
      (d.dot(axis) >= 0 ? part1 : part2).push_back(v);
    }
    if (!part1.empty() && !part2.empty()) {
      splitInto(grid, std::move(part1), component, ids, depth + 1);
      splitInto(grid, std::move(part2), component, ids, depth + 1);
      return;
    }
  }
  // A piece identical to a cluster dissolved in this update is that cluster: keep its id and
  // viewpoints (it is neither added nor removed).
  for (std::size_t r = 0; r < retired_.size(); ++r) {
    if (retired_[r].voxels.size() != k.voxels.size() || retired_[r].voxels != k.voxels) continue;
    FrontierCluster old = std::move(retired_[r]);
    retired_.erase(retired_.begin() + static_cast<std::ptrdiff_t>(r));
    old.component = component;
    ids.push_back(old.id);
    ++stats_.clusters_kept;
    auto it = std::lower_bound(clusters_.begin(), clusters_.end(), old.id,
                               [](const FrontierCluster& c, ClusterId x) { return c.id < x; });
    clusters_.insert(it, std::move(old));
    return;
  }
  k.id = next_cluster_id_++;
  k.component = component;
  k.viewpoints = sampleViewpoints(grid, k.centroid_W, k.coverage_cells);
  ids.push_back(k.id);
  added_.push_back(k.id);
  clusters_.push_back(std::move(k));  // ids increase, so clusters_ stays sorted
}

bool FrontierMap::isInvalidated(const map::OccupancyGrid& grid, ClusterId id,
                                const IndexBox& update_box) const {
  const FrontierCluster* k = find(id);
  if (k == nullptr) return true;
  if (k->index_box.intersected(update_box).empty()) return false;
  for (VoxelAddress a : k->voxels) {
    const Index3 i = geometry_.addressToIndex(a);
    if (update_box.contains(i) && !frontierAt(grid, a, i)) return true;
  }
  return false;
}

const FrontierCluster* FrontierMap::find(ClusterId id) const {
  auto it = std::lower_bound(clusters_.begin(), clusters_.end(), id,
                             [](const FrontierCluster& k, ClusterId x) { return k.id < x; });
  return it != clusters_.end() && it->id == id ? &*it : nullptr;
}

ClusterId FrontierMap::clusterOf(VoxelAddress voxel) const {
  if (voxel < 0 || voxel >= geometry_.numVoxels()) return kNoCluster;
  const std::int32_t slot = owner_.get(voxel);
  if (slot < 0) return kNoCluster;
  for (ClusterId id : components_[static_cast<std::size_t>(slot)].clusters) {
    const FrontierCluster* k = find(id);
    if (k != nullptr && std::binary_search(k->voxels.begin(), k->voxels.end(), voxel)) return id;
  }
  return kNoCluster;
}

bool FrontierMap::isFrontier(VoxelAddress voxel) const {
  return voxel >= 0 && voxel < geometry_.numVoxels() && owner_.get(voxel) >= 0;
}

int FrontierMap::numActiveClusters() const {
  int n = 0;
  for (const FrontierCluster& k : clusters_) n += k.dormant() ? 0 : 1;
  return n;
}

}  // namespace stem::frontier
