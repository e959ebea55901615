#include "stem/gain/object_finder.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "stem/core/error.h"

namespace stem::gain {
namespace {

/// Priorities are stored as float; a link condition |dp| <= limit tolerates their rounding.
constexpr double kPriorityTolerance = 1e-6;

double volume(const AlignedBox& box) {
  const Vec3 e = box.size();
  return (e.array() > 0.0).all() ? e.x() * e.y() * e.z() : 0.0;
}

AlignedBox unionBox(const AlignedBox& a, const AlignedBox& b) {
  return {a.min.cwiseMin(b.min), a.max.cwiseMax(b.max)};
}

void absorb(SemanticObject& into, const SemanticObject& other) {
  into.box_W = unionBox(into.box_W, other.box_W);
  into.priority = 0.5 * (into.priority + other.priority);
  into.voxels += other.voxels;
}

/// Index offsets whose centre distance is within `tolerance_m` (the centre excluded), in a fixed
/// order (x, then y, then z ascending).
std::vector<Index3> linkOffsets(double tolerance_m, double resolution_m) {
  const int reach = static_cast<int>(std::floor(tolerance_m / resolution_m + 1e-9));
  const double limit = (tolerance_m / resolution_m) * (tolerance_m / resolution_m) * (1.0 + 1e-9);
  std::vector<Index3> offsets;
  for (int dx = -reach; dx <= reach; ++dx) {
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dz = -reach; dz <= reach; ++dz) {
        const int d2 = dx * dx + dy * dy + dz * dz;
        if (d2 == 0 || static_cast<double>(d2) > limit) continue;
        offsets.emplace_back(dx, dy, dz);
      }
    }
  }
  return offsets;
}

}  // namespace

void ObjectFinderConfig::validate() const {
  constexpr const char* kOwner = "ObjectFinderConfig";
  checkField(std::isfinite(min_priority) && min_priority >= 1.0 && min_priority <= 1e6, kOwner,
             "min_priority", min_priority, "must be in [1, 1e6]");
  checkField(std::isfinite(cluster_tolerance_m) && cluster_tolerance_m > 0.0 &&
                 cluster_tolerance_m <= 10.0,
             kOwner, "cluster_tolerance_m", cluster_tolerance_m, "must be in (0, 10] m");
  checkField(std::isfinite(max_priority_difference) && max_priority_difference >= 0.0, kOwner,
             "max_priority_difference", max_priority_difference, "must be finite and >= 0");
  checkField(min_cluster_size >= 1, kOwner, "min_cluster_size", min_cluster_size, "must be >= 1");
  checkField(max_cluster_size >= min_cluster_size, kOwner, "max_cluster_size", max_cluster_size,
             "must be >= min_cluster_size");
  checkField(std::isfinite(box_padding_m) && box_padding_m > 0.0 && box_padding_m <= 1.0, kOwner,
             "box_padding_m", box_padding_m, "must be in (0, 1] m");
  checkField(std::isfinite(local_overlap_threshold) && local_overlap_threshold >= 0.0 &&
                 local_overlap_threshold < 1.0,
             kOwner, "local_overlap_threshold", local_overlap_threshold, "must be in [0, 1)");
  checkField(std::isfinite(global_overlap_threshold) && global_overlap_threshold >= 0.0 &&
                 global_overlap_threshold < 1.0,
             kOwner, "global_overlap_threshold", global_overlap_threshold, "must be in [0, 1)");
  checkField(std::isfinite(max_merge_priority_difference) && max_merge_priority_difference >= 0.0,
             kOwner, "max_merge_priority_difference", max_merge_priority_difference,
             "must be finite and >= 0");
}

std::array<Vec3, 8> SemanticObject::corners_W() const {
  std::array<Vec3, 8> corners;
  for (int k = 0; k < 8; ++k) {
    corners[static_cast<std::size_t>(k)] =
        Vec3((k & 1) ? box_W.max.x() : box_W.min.x(), (k & 2) ? box_W.max.y() : box_W.min.y(),
             (k & 4) ? box_W.max.z() : box_W.min.z());
  }
  return corners;
}

OverlapRatios overlapRatios(const AlignedBox& a, const AlignedBox& b) {
  const AlignedBox inter{a.min.cwiseMax(b.min), a.max.cwiseMin(b.max)};
  const double vi = volume(inter);
  if (vi <= 0.0) return {};
  const double va = volume(a);
  const double vb = volume(b);
  return {va > 0.0 ? vi / va : 0.0, vb > 0.0 ? vi / vb : 0.0};
}

bool objectsSimilar(const SemanticObject& a, const SemanticObject& b, double overlap_threshold,
                    double max_priority_difference) {
  if (std::abs(a.priority - b.priority) > max_priority_difference + kPriorityTolerance) {
    return false;
  }
  const OverlapRatios r = overlapRatios(a.box_W, b.box_W);
  return r.of_a > overlap_threshold || r.of_b > overlap_threshold;
}

ObjectFinder::ObjectFinder(const ObjectFinderConfig& config) : config_(config) {
  config_.validate();
}

std::vector<SemanticObject> ObjectFinder::detect(const map::PriorityGrid& priorities,
                                                 const map::OccupancyGrid& occupancy,
                                                 const IndexBox& local_box,
                                                 ObjectFinderStats* stats) const {
  if (priorities.geometry() != occupancy.geometry()) {
    fail("ObjectFinder: the priority and occupancy grids must share their geometry");
  }
  const GridGeometry& g = occupancy.geometry();
  ObjectFinderStats local;

  // 1. Points, ascending address (forEachObserved visits x, y, z ascending = address order).
  std::vector<VoxelAddress> addresses;
  std::vector<double> values;
  priorities.forEachObserved(local_box, [&](const Index3& i, float p) {
    if (static_cast<double>(p) < config_.min_priority || !occupancy.isOccupied(i)) return;
    addresses.push_back(g.indexToAddress(i));
    values.push_back(static_cast<double>(p));
  });
  local.points = static_cast<std::int64_t>(addresses.size());

  // 2. Connected components of the link graph (breadth first from the lowest unvisited address).
  const std::vector<Index3> offsets = linkOffsets(config_.cluster_tolerance_m, g.resolution());
  const double max_dp = config_.max_priority_difference + kPriorityTolerance;
  std::vector<std::uint8_t> visited(addresses.size(), 0);
  std::vector<std::size_t> members;
  std::vector<SemanticObject> objects;
  const auto lookup = [&](VoxelAddress a) -> std::ptrdiff_t {
    const auto it = std::lower_bound(addresses.begin(), addresses.end(), a);
    return (it != addresses.end() && *it == a) ? it - addresses.begin() : -1;
  };
  for (std::size_t seed = 0; seed < addresses.size(); ++seed) {
    if (visited[seed]) continue;
    visited[seed] = 1;
    members.assign(1, seed);
    for (std::size_t head = 0; head < members.size(); ++head) {
      const std::size_t current = members[head];
      const Index3 ci = g.addressToIndex(addresses[current]);
      for (const Index3& d : offsets) {
        const Index3 ni = ci + d;
        if (!g.contains(ni)) continue;
        const std::ptrdiff_t n = lookup(g.indexToAddress(ni));
        if (n < 0) continue;
        const auto k = static_cast<std::size_t>(n);
        if (visited[k] || std::abs(values[k] - values[current]) > max_dp) continue;
        visited[k] = 1;
        members.push_back(k);
      }
    }
    ++local.clusters;
    const int size = static_cast<int>(members.size());
    if (size < config_.min_cluster_size) {
      ++local.clusters_too_small;
      continue;
    }
    if (size > config_.max_cluster_size) {
      ++local.clusters_too_large;
      continue;
    }
    // 3. Padded box of the voxel centres and mean priority.
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = -lo;
    double sum = 0.0;
    for (const std::size_t m : members) {
      const Vec3 c = g.indexToPosition(g.addressToIndex(addresses[m]));
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
      sum += values[m];
    }
    SemanticObject object;
    object.box_W = {lo - Vec3::Constant(config_.box_padding_m),
                    hi + Vec3::Constant(config_.box_padding_m)};
    object.priority = sum / static_cast<double>(size);
    object.voxels = size;
    objects.push_back(object);
  }
  local.objects_detected = static_cast<int>(objects.size());
  if (stats != nullptr) *stats = local;
  return objects;
}

const std::vector<SemanticObject>& ObjectFinder::update(const map::PriorityGrid& priorities,
                                                        const map::OccupancyGrid& occupancy,
                                                        const IndexBox& local_box) {
  ObjectFinderStats stats;
  const std::vector<SemanticObject> detected = detect(priorities, occupancy, local_box, &stats);

  // 4. Fuse each new object into the first similar global object, else append it.
  for (const SemanticObject& object : detected) {
    auto it = std::find_if(objects_.begin(), objects_.end(), [&](const SemanticObject& global) {
      return objectsSimilar(object, global, config_.local_overlap_threshold,
                            config_.max_merge_priority_difference);
    });
    if (it != objects_.end()) {
      absorb(*it, object);
      ++stats.merged_into_existing;
    } else {
      SemanticObject added = object;
      added.id = next_id_++;
      objects_.push_back(added);
      ++stats.appended;
    }
  }

  // 5. One pass of pairwise merging: later objects are absorbed by earlier ones.
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    std::size_t j = i + 1;
    while (j < objects_.size()) {
      if (objectsSimilar(objects_[i], objects_[j], config_.global_overlap_threshold,
                         config_.max_merge_priority_difference)) {
        absorb(objects_[i], objects_[j]);
        objects_.erase(objects_.begin() + static_cast<std::ptrdiff_t>(j));
        ++stats.merged_globally;
      } else {
        ++j;
      }
    }
  }
  stats_ = stats;
  return objects_;
}

}  // namespace stem::gain
