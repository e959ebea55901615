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

bool isFrontierVoxel(const OccupancyGrid& grid, const Index3& i, double min_height_m) {
  const GridGeometry& g = grid.geometry();
  if (!g.contains(i) || !grid.inExplorationBox(i)) return false;
  if (g.indexToPosition(i).z() < min_height_m) return false;
  if (grid.state(i) != VoxelState::kFree) return false;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      Index3 n = i;
      n[axis] += sign;
      if (grid.state(n) == VoxelState::kUnknown) return true;
    }
  }
  return false;
}

bool isInLevelFrustum(const CameraIntrinsics& camera, const Vec3& position_W, double yaw_rad,
                      const Vec3& p_W) {
  return inFrustum(camera, p_W - position_W, std::cos(yaw_rad), std::sin(yaw_rad));
}

bool isVoxelVisible(const OccupancyGrid& grid, const CameraIntrinsics& camera,
                    const Vec3& position_W, double yaw_rad, VoxelAddress voxel) {
  const GridGeometry& g = grid.geometry();
  if (voxel < 0 || voxel >= g.numVoxels()) return false;
  const Vec3 p = g.indexToPosition(g.addressToIndex(voxel));
  if (!isInLevelFrustum(camera, position_W, yaw_rad, p)) return false;
  return grid.isSegmentClear(position_W, p, RayBlocking::kInflatedOrUnknown, true);
}

int visibleVoxels(const OccupancyGrid& grid, const CameraIntrinsics& camera, const Vec3& position_W,
                  double yaw_rad, std::span<const VoxelAddress> voxels,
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

// ---------------------------------------------------------------------------------------------
// FrontierMap

FrontierMap::FrontierMap(const FrontierConfig& config, const OccupancyGrid& grid)
    : config_(config), geometry_(grid.geometry()) {
  config_.validate();
  const double r = geometry_.resolution();
  const int k_min =
      static_cast<int>(std::ceil((config_.min_height_m - geometry_.origin().z()) / r - 0.5 - 1e-9));
  frontier_box_ = grid.explorationIndexBox();
  frontier_box_.min.z() = std::max(frontier_box_.min.z(), k_min);
  owner_.assign(static_cast<std::size_t>(geometry_.numVoxels()), -1);
}

bool FrontierMap::frontierAt(const OccupancyGrid& grid, VoxelAddress a, const Index3& i) const {
  if (!frontier_box_.contains(i)) return false;
  if (grid.stateAt(a) != VoxelState::kFree) return false;
  const Index3& dims = geometry_.dims();
  const VoxelAddress sz = 1;
  const VoxelAddress sy = dims.z();
  const VoxelAddress sx = static_cast<VoxelAddress>(dims.y()) * dims.z();
  if (i.x() > 0 && grid.stateAt(a - sx) == VoxelState::kUnknown) return true;
  if (i.x() + 1 < dims.x() && grid.stateAt(a + sx) == VoxelState::kUnknown) return true;
  if (i.y() > 0 && grid.stateAt(a - sy) == VoxelState::kUnknown) return true;
  if (i.y() + 1 < dims.y() && grid.stateAt(a + sy) == VoxelState::kUnknown) return true;
  if (i.z() > 0 && grid.stateAt(a - sz) == VoxelState::kUnknown) return true;
  if (i.z() + 1 < dims.z() && grid.stateAt(a + sz) == VoxelState::kUnknown) return true;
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
    owner_[static_cast<std::size_t>(v)] = -1;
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

void FrontierMap::update(const OccupancyGrid& grid, const IndexBox& update_box) {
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
        if (owner_[static_cast<std::size_t>(a)] == -1 && frontierAt(grid, a, i)) grow(grid, a);
      }
    }
  }
  for (std::size_t k = 0; k < seeds_.size(); ++k) {
    const VoxelAddress a = seeds_[k];
    if (owner_[static_cast<std::size_t>(a)] != -1) continue;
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

void FrontierMap::grow(const OccupancyGrid& grid, VoxelAddress seed) {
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
  owner_[static_cast<std::size_t>(seed)] = slot;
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
          const std::int32_t owner = owner_[static_cast<std::size_t>(na)];
          if (owner == slot) continue;
          if (!frontierAt(grid, na, n)) continue;
          // A frontier voxel of another component touches this one: that component is no longer
          // maximal, dissolve it and absorb its voxels.
          if (owner >= 0) dissolve(owner);
          owner_[static_cast<std::size_t>(na)] = slot;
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

void FrontierMap::buildClusters(const OccupancyGrid& grid, int slot) {
  std::vector<ClusterId> ids;
  const Component& c = components_[static_cast<std::size_t>(slot)];
  splitInto(grid, c.voxels, c.id, ids, 0);
  components_[static_cast<std::size_t>(slot)].clusters = std::move(ids);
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

void FrontierMap::splitInto(const OccupancyGrid& grid, std::vector<VoxelAddress> voxels,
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

bool FrontierMap::isAdmissibleViewpoint(const OccupancyGrid& grid, const Vec3& position_W) const {
  if (!position_W.allFinite() || !grid.explorationBox().contains(position_W)) return false;
  if (grid.state(position_W) != VoxelState::kFree) return false;
  if (grid.isInflatedOccupied(position_W)) return false;
  const Index3 c = geometry_.positionToIndex(position_W);
  if (!grid.clearOfMapBorder(c)) return false;
  const int n =
      static_cast<int>(std::floor(config_.viewpoint_clearance_m / geometry_.resolution() + 1e-9));
  for (int dx = -n; dx <= n; ++dx) {
    for (int dy = -n; dy <= n; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const VoxelState s = grid.state(Index3(c.x() + dx, c.y() + dy, c.z() + dz));
        if (s == VoxelState::kUnknown || s == VoxelState::kOutside) return false;
      }
    }
  }
  return true;
}

std::vector<Viewpoint> FrontierMap::sampleViewpoints(const OccupancyGrid& grid,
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
      const Vec3 q = centroid_W + radius * Vec3(std::cos(phi), std::sin(phi), 0.0);
      ++stats_.candidates_tested;
      if (!isAdmissibleViewpoint(grid, q)) continue;
      ++stats_.candidates_admissible;

      near.clear();
      for (std::size_t k = 0; k < points.size(); ++k) {
        if ((points[k] - q).head<2>().squaredNorm() <= reach2) near.push_back(static_cast<int>(k));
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
            ray[k] = grid.isSegmentClear(q, p, RayBlocking::kInflatedOrUnknown, true) ? 1 : 0;
          }
          counts[y] += ray[k];
        };
        test(0);
        if (num_grid_yaws == 0) continue;
        if (2 * yaw_window + 1 >= num_grid_yaws) {
          for (int y = 1; y <= num_grid_yaws; ++y) test(static_cast<std::size_t>(y));
          continue;
        }
        const double bearing = std::atan2(d.y(), d.x());
        const int centre =
            static_cast<int>(std::lround((bearing + kPi) / config_.yaw_search_step_rad));
        for (int o = -yaw_window; o <= yaw_window; ++o) {
          const int g = ((centre + o) % num_grid_yaws + num_grid_yaws) % num_grid_yaws;
          test(static_cast<std::size_t>(g) + 1);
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

void FrontierMap::resampleViewpoints(const OccupancyGrid& grid, std::span<const ClusterId> ids) {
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
    const std::int32_t slot = owner_[static_cast<std::size_t>(k.voxels.front())];
    STEM_ASSERT(slot >= 0, "cluster voxel without component");
    for (ClusterId& cid : components_[static_cast<std::size_t>(slot)].clusters) {
      if (cid == id) cid = k.id;
    }
    added_.push_back(k.id);
    clusters_.push_back(std::move(k));
  }
  std::sort(removed_.begin(), removed_.end());
}

bool FrontierMap::isInvalidated(const OccupancyGrid& grid, ClusterId id,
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
  const std::int32_t slot = owner_[static_cast<std::size_t>(voxel)];
  if (slot < 0) return kNoCluster;
  for (ClusterId id : components_[static_cast<std::size_t>(slot)].clusters) {
    const FrontierCluster* k = find(id);
    if (k != nullptr && std::binary_search(k->voxels.begin(), k->voxels.end(), voxel)) return id;
  }
  return kNoCluster;
}

bool FrontierMap::isFrontier(VoxelAddress voxel) const {
  return voxel >= 0 && voxel < geometry_.numVoxels() &&
         owner_[static_cast<std::size_t>(voxel)] >= 0;
}

int FrontierMap::numActiveClusters() const {
  int n = 0;
  for (const FrontierCluster& k : clusters_) n += k.dormant() ? 0 : 1;
  return n;
}

}  // namespace stem::frontier
