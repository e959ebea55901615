#include "stem/perception/priority_cloud.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <numeric>
#include <utility>
#include <vector>

#include "stem/core/error.h"

namespace stem::perception {
namespace {

/// nanoflann dataset adaptor over a map::PriorityCloud (positions only).
struct CloudAdaptor {
  const map::PriorityCloud& cloud;
  std::size_t kdtree_get_point_count() const { return cloud.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return cloud[i].p_W[static_cast<int>(dim)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>,
                                        CloudAdaptor, 3, std::size_t>;

}  // namespace

void BackProjectionConfig::validate() const {
  constexpr const char* kOwner = "BackProjectionConfig";
  checkField(pixel_skip >= 1 && pixel_skip <= 1024, kOwner, "pixel_skip", pixel_skip,
             "must be in [1, 1024]");
  checkField(border_margin_px >= 0 && border_margin_px <= 4096, kOwner, "border_margin_px",
             border_margin_px, "must be in [0, 4096] px");
  checkField(std::isfinite(min_depth_m) && min_depth_m >= 0, kOwner, "min_depth_m", min_depth_m,
             "must be finite and >= 0 m");
  checkField(std::isfinite(max_ray_length_m) && max_ray_length_m > min_depth_m, kOwner,
             "max_ray_length_m", max_ray_length_m, "must be finite and > min_depth_m");
}

BackProjectionConfig BackProjectionConfig::fromOccupancy(const map::OccupancyConfig& config) {
  BackProjectionConfig out;
  out.pixel_skip = config.pixel_skip;
  out.border_margin_px = config.border_margin_px;
  out.min_depth_m = config.min_depth_m;
  out.max_ray_length_m = config.max_ray_length_m;
  return out;
}

void backProjectPriorityMask(const DepthImage& depth, const PriorityMask& mask,
                             const CameraIntrinsics& intrinsics, const Transform& T_W_C,
                             const BackProjectionConfig& config, map::PriorityCloud& out) {
  config.validate();
  intrinsics.validate();
  if (depth.empty() || mask.empty()) {
    fail("backProjectPriorityMask: empty ", depth.empty() ? "depth image" : "priority mask");
  }
  if (!depth.sameShape(mask)) {
    fail("backProjectPriorityMask: depth image is ", depth.width(), " x ", depth.height(),
         " px but the priority mask is ", mask.width(), " x ", mask.height(), " px");
  }
  if (!depth.sameShape(intrinsics.width, intrinsics.height)) {
    fail("backProjectPriorityMask: images are ", depth.width(), " x ", depth.height(),
         " px but the intrinsics are ", intrinsics.width, " x ", intrinsics.height, " px");
  }
  if (!T_W_C.matrix().allFinite()) fail("backProjectPriorityMask: T_W_C is not finite");
  out.clear();
  const double max_len_sq = config.max_ray_length_m * config.max_ray_length_m;
  for (int v = config.border_margin_px; v < depth.height() - config.border_margin_px;
       v += config.pixel_skip) {
    for (int u = config.border_margin_px; u < depth.width() - config.border_margin_px;
         u += config.pixel_skip) {
      const std::uint8_t priority = mask.at(u, v);
      if (priority == 0) continue;
      const float d = depth.at(u, v);
      if (!std::isfinite(d) || !(d >= config.min_depth_m) || d <= 0.0f) continue;
      const Vec3 p_C = intrinsics.pixelRay(u, v) * static_cast<double>(d);
      if (p_C.squaredNorm() > max_len_sq) continue;
      out.push_back({T_W_C * p_C, static_cast<float>(priority)});
    }
  }
}

map::PriorityCloud backProjectPriorityMask(const DepthImage& depth, const PriorityMask& mask,
                                           const CameraIntrinsics& intrinsics,
                                           const Transform& T_W_C,
                                           const BackProjectionConfig& config) {
  map::PriorityCloud out;
  backProjectPriorityMask(depth, mask, intrinsics, T_W_C, config, out);
  return out;
}

map::PriorityCloud voxelGridFilter(const map::PriorityCloud& cloud, double leaf_m) {
  checkField(std::isfinite(leaf_m) && leaf_m > 0, "voxelGridFilter", "leaf_m", leaf_m,
             "must be finite and > 0 m");
  struct Keyed {
    std::int64_t x, y, z;
    std::size_t index;
  };
  std::vector<Keyed> keyed;
  keyed.reserve(cloud.size());
  const double inv = 1.0 / leaf_m;
  constexpr double kLimit = 4.0e18;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Vec3 s = cloud[i].p_W * inv;
    if (!s.allFinite() || (s.array().abs() > kLimit).any()) continue;  // drops invalid points
    keyed.push_back({static_cast<std::int64_t>(std::floor(s.x())),
                     static_cast<std::int64_t>(std::floor(s.y())),
                     static_cast<std::int64_t>(std::floor(s.z())), i});
  }
  std::sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.z != b.z) return a.z < b.z;
    return a.index < b.index;
  });
  map::PriorityCloud out;
  for (std::size_t k = 0; k < keyed.size();) {
    std::size_t end = k;
    Vec3 sum = Vec3::Zero();
    double priority_sum = 0.0;
    while (end < keyed.size() && keyed[end].x == keyed[k].x && keyed[end].y == keyed[k].y &&
           keyed[end].z == keyed[k].z) {
      sum += cloud[keyed[end].index].p_W;
      priority_sum += cloud[keyed[end].index].priority;
      ++end;
    }
    const double n = static_cast<double>(end - k);
    out.push_back({sum / n, static_cast<float>(priority_sum / n)});
    k = end;
  }
  return out;
}

map::PriorityCloud removeStatisticalOutliers(const map::PriorityCloud& cloud, int k,
                                             double stddev_multiplier) {
  checkField(k >= 1 && k <= 1000, "removeStatisticalOutliers", "k", k, "must be in [1, 1000]");
  checkField(std::isfinite(stddev_multiplier) && stddev_multiplier >= 0,
             "removeStatisticalOutliers", "stddev_multiplier", stddev_multiplier,
             "must be finite and >= 0");
  const auto kk = static_cast<std::size_t>(k);
  if (cloud.size() <= kk) return cloud;
  for (const map::PriorityPoint& p : cloud) {
    if (!p.p_W.allFinite()) fail("removeStatisticalOutliers: the cloud has a non-finite point");
  }
  const CloudAdaptor adaptor{cloud};
  const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  std::vector<std::size_t> indices(kk + 1);
  std::vector<double> dists_sq(kk + 1);
  std::vector<double> mean_dist(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::size_t found =
        tree.knnSearch(cloud[i].p_W.data(), kk + 1, indices.data(), dists_sq.data());
    // The query point itself is among the results (distance 0); skip exactly one self match.
    double sum = 0.0;
    std::size_t used = 0;
    bool self_skipped = false;
    for (std::size_t j = 0; j < found; ++j) {
      if (!self_skipped && indices[j] == i) {
        self_skipped = true;
        continue;
      }
      if (used == kk) break;
      sum += std::sqrt(dists_sq[j]);
      ++used;
    }
    mean_dist[i] = used > 0 ? sum / static_cast<double>(used) : 0.0;
  }
  const double n = static_cast<double>(cloud.size());
  const double mean = std::accumulate(mean_dist.begin(), mean_dist.end(), 0.0) / n;
  double var = 0.0;
  for (const double d : mean_dist) var += (d - mean) * (d - mean);
  const double stddev = std::sqrt(var / (n - 1.0));
  const double threshold = mean + stddev_multiplier * stddev;
  map::PriorityCloud out;
  out.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (mean_dist[i] <= threshold) out.push_back(cloud[i]);
  }
  return out;
}

map::PriorityCloud removeRadiusOutliers(const map::PriorityCloud& cloud, double radius_m,
                                        int min_neighbours) {
  checkField(std::isfinite(radius_m) && radius_m > 0, "removeRadiusOutliers", "radius_m", radius_m,
             "must be finite and > 0 m");
  checkField(min_neighbours >= 0, "removeRadiusOutliers", "min_neighbours", min_neighbours,
             "must be >= 0");
  if (cloud.empty() || min_neighbours == 0) return cloud;
  for (const map::PriorityPoint& p : cloud) {
    if (!p.p_W.allFinite()) fail("removeRadiusOutliers: the cloud has a non-finite point");
  }
  const CloudAdaptor adaptor{cloud};
  const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  std::vector<std::pair<std::size_t, double>> matches;
  nanoflann::SearchParams params;
  params.sorted = false;
  map::PriorityCloud out;
  out.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::size_t found =
        tree.radiusSearch(cloud[i].p_W.data(), radius_m * radius_m, matches, params);
    // `found` includes the point itself.
    if (found >= static_cast<std::size_t>(min_neighbours) + 1) out.push_back(cloud[i]);
  }
  return out;
}

std::string_view toString(OutlierFilter filter) {
  switch (filter) {
    case OutlierFilter::kNone:
      return "none";
    case OutlierFilter::kStatistical:
      return "statistical";
    case OutlierFilter::kRadius:
      return "radius";
  }
  return "invalid";
}

OutlierFilter parseOutlierFilter(std::string_view name, std::string_view where) {
  for (const OutlierFilter f :
       {OutlierFilter::kNone, OutlierFilter::kStatistical, OutlierFilter::kRadius}) {
    if (toString(f) == name) return f;
  }
  fail(where, ": unknown outlier filter '", name, "' (accepted: none, statistical, radius)");
}

void PriorityCloudFilterConfig::validate() const {
  constexpr const char* kOwner = "PriorityCloudFilterConfig";
  checkField(std::isfinite(voxel_leaf_m) && voxel_leaf_m >= 0, kOwner, "voxel_leaf_m", voxel_leaf_m,
             "must be finite and >= 0 m (0 disables)");
  checkField(statistical_k >= 1 && statistical_k <= 1000, kOwner, "statistical_k", statistical_k,
             "must be in [1, 1000]");
  checkField(std::isfinite(statistical_stddev_multiplier) && statistical_stddev_multiplier >= 0,
             kOwner, "statistical_stddev_multiplier", statistical_stddev_multiplier,
             "must be finite and >= 0");
  checkField(std::isfinite(radius_m) && radius_m > 0, kOwner, "radius_m", radius_m,
             "must be finite and > 0 m");
  checkField(radius_min_neighbours >= 0, kOwner, "radius_min_neighbours", radius_min_neighbours,
             "must be >= 0");
}

PriorityCloudFilterConfig PriorityCloudFilterConfig::stemOriginal() {
  PriorityCloudFilterConfig config;
  config.voxel_leaf_m = 0.08;
  config.outlier_filter = OutlierFilter::kRadius;
  config.radius_m = 0.2;
  config.radius_min_neighbours = 3;
  return config;
}

map::PriorityCloud filterPriorityCloud(const map::PriorityCloud& cloud,
                                       const PriorityCloudFilterConfig& config) {
  config.validate();
  map::PriorityCloud filtered =
      config.voxel_leaf_m > 0 ? voxelGridFilter(cloud, config.voxel_leaf_m) : cloud;
  switch (config.outlier_filter) {
    case OutlierFilter::kNone:
      return filtered;
    case OutlierFilter::kStatistical:
      return removeStatisticalOutliers(filtered, config.statistical_k,
                                       config.statistical_stddev_multiplier);
    case OutlierFilter::kRadius:
      return removeRadiusOutliers(filtered, config.radius_m, config.radius_min_neighbours);
  }
  return filtered;
}

}  // namespace stem::perception
