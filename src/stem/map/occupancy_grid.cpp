#include "stem/map/occupancy_grid.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "stem/core/error.h"
#include "stem/map/raycast.h"

namespace stem::map {
namespace {

constexpr std::uint32_t kStampHit = 1u;
constexpr std::uint32_t kStampCast = 2u;
constexpr std::uint32_t kMaxFrame = (1u << 30) - 1u;

float logit(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

bool isProbability(double p) { return std::isfinite(p) && p > 0.0 && p < 1.0; }

}  // namespace

std::string_view toString(VoxelState state) {
  switch (state) {
    case VoxelState::kUnknown:
      return "unknown";
    case VoxelState::kFree:
      return "free";
    case VoxelState::kOccupied:
      return "occupied";
    case VoxelState::kOutside:
      return "outside";
  }
  return "invalid";
}

void OccupancyConfig::validate() const {
  constexpr const char* kOwner = "OccupancyConfig";
  checkField(std::isfinite(resolution_m) && resolution_m > 0, kOwner, "resolution_m", resolution_m,
             "must be finite and > 0 m");
  checkField(isProbability(p_hit) && p_hit > 0.5, kOwner, "p_hit", p_hit, "must be in (0.5, 1)");
  checkField(isProbability(p_miss) && p_miss < 0.5, kOwner, "p_miss", p_miss,
             "must be in (0, 0.5)");
  checkField(isProbability(p_occ), kOwner, "p_occ", p_occ, "must be in (0, 1)");
  checkField(isProbability(p_min) && p_min < p_occ, kOwner, "p_min", p_min,
             "must be in (0, p_occ)");
  checkField(isProbability(p_max) && p_max > p_occ, kOwner, "p_max", p_max,
             "must be in (p_occ, 1)");
  checkField(std::isfinite(inflation_radius_m) && inflation_radius_m >= 0 &&
                 inflation_radius_m <= 19 * resolution_m,
             kOwner, "inflation_radius_m", inflation_radius_m,
             "must be in [0, 19 * resolution_m] m");
  checkField(inflation_margin_voxels >= 0 && inflation_margin_voxels <= 5, kOwner,
             "inflation_margin_voxels", inflation_margin_voxels, "must be in [0, 5]");
  checkField(!std::isfinite(inflation_radius_m) || inflationVoxels() <= 19, kOwner,
             "inflation_radius_m", inflation_radius_m,
             "gives more than 19 inflation voxels with inflation_margin_voxels");
  checkField(pixel_skip >= 1 && pixel_skip <= 1024, kOwner, "pixel_skip", pixel_skip,
             "must be in [1, 1024]");
  checkField(border_margin_px >= 0 && border_margin_px <= 4096, kOwner, "border_margin_px",
             border_margin_px, "must be in [0, 4096] px");
  checkField(std::isfinite(min_depth_m) && min_depth_m >= 0, kOwner, "min_depth_m", min_depth_m,
             "must be finite and >= 0 m");
  checkField(std::isfinite(max_ray_length_m) && max_ray_length_m > min_depth_m, kOwner,
             "max_ray_length_m", max_ray_length_m, "must be finite and > min_depth_m");
}

OccupancyConfig OccupancyConfig::stemOriginal() {
  OccupancyConfig config;
  config.p_hit = 0.68;
  config.p_miss = 0.48;
  config.p_min = 0.12;
  config.p_max = 0.99;
  config.p_occ = 0.70;
  config.max_ray_length_m = 3.0;
  config.pixel_skip = 4;
  config.border_margin_px = 2;
  config.min_depth_m = 0.2;
  return config;
}

float OccupancyConfig::logOddsHit() const { return logit(p_hit); }
float OccupancyConfig::logOddsMiss() const { return logit(p_miss); }
float OccupancyConfig::logOddsMin() const { return logit(p_min); }
float OccupancyConfig::logOddsMax() const { return logit(p_max); }
float OccupancyConfig::logOddsOccupied() const { return logit(p_occ); }
int OccupancyConfig::inflationVoxels() const {
  return unknownClearanceVoxels() + inflation_margin_voxels;
}
int OccupancyConfig::unknownClearanceVoxels() const {
  return static_cast<int>(std::ceil(inflation_radius_m / resolution_m - 1e-9));
}

OccupancyGrid::OccupancyGrid(const OccupancyConfig& config, const AlignedBox& map_bounds,
                             const AlignedBox& exploration_box)
    : config_(config) {
  config_.validate();
  geometry_ = GridGeometry(map_bounds, config_.resolution_m);
  if (!exploration_box.isValid()) {
    fail("OccupancyGrid: exploration box must be finite with max > min on every axis, got min (",
         exploration_box.min.transpose(), ") max (", exploration_box.max.transpose(), ")");
  }
  const AlignedBox covered = geometry_.bounds();
  constexpr double kTolerance = 1e-9;
  if ((exploration_box.min.array() < covered.min.array() - kTolerance).any() ||
      (exploration_box.max.array() > covered.max.array() + kTolerance).any()) {
    fail("OccupancyGrid: exploration box min (", exploration_box.min.transpose(), ") max (",
         exploration_box.max.transpose(), ") must lie inside the map bounds min (",
         covered.min.transpose(), ") max (", covered.max.transpose(), ")");
  }
  exploration_box_ = exploration_box;
  exploration_index_box_ = geometry_.indexBoxOf(exploration_box);
  counts_.total = exploration_index_box_.volume();

  l_hit_ = config_.logOddsHit();
  l_miss_ = config_.logOddsMiss();
  l_min_ = config_.logOddsMin();
  l_max_ = config_.logOddsMax();
  l_occ_ = config_.logOddsOccupied();
  inflation_voxels_ = config_.inflationVoxels();
  border_clear_index_box_ = IndexBox{Index3::Zero(), geometry_.dims()}.inflated(-inflation_voxels_);
  if (config_.floor_is_solid) {
    border_clear_index_box_.min.z() = std::max(border_clear_index_box_.min.z(),
                                               exploration_index_box_.min.z() + inflation_voxels_);
  }
  if (config_.ceiling_is_solid) {
    border_clear_index_box_.max.z() = std::min(border_clear_index_box_.max.z(),
                                               exploration_index_box_.max.z() - inflation_voxels_);
  }

  const auto n = static_cast<std::size_t>(geometry_.numVoxels());
  log_odds_.assign(n, kUnknownLogOdds);
  inflation_count_.assign(n, 0);
  obstacle_flags_.assign(n, 0);
  stamp_.assign(n, 0);
  unknown_near_count_.assign(0, 0);
  if (config_.track_unknown_clearance) {
    // Every voxel starts unknown: the count is the number of map voxels in the clipped cube.
    unknown_clearance_voxels_ = config_.unknownClearanceVoxels();
    const Index3& dims = geometry_.dims();
    auto extent = [&](int i, int axis) {
      return std::min(i + unknown_clearance_voxels_, dims[axis] - 1) -
             std::max(i - unknown_clearance_voxels_, 0) + 1;
    };
    // Unallocated pages read 1: no voxel within their cubes was ever known, and every cube holds
    // its own (unknown) voxel, so their counts are positive, which is all isNearUnknownAt reads.
    const GridGeometry geometry = geometry_;
    unknown_near_count_.assign(
        n, 1, [geometry, extent](std::int64_t first, std::int64_t count, std::uint16_t* out) {
          for (std::int64_t k = 0; k < count; ++k) {
            const Index3 i = geometry.addressToIndex(first + k);
            out[k] =
                static_cast<std::uint16_t>(extent(i.x(), 0) * extent(i.y(), 1) * extent(i.z(), 2));
          }
        });
  }
}

double OccupancyGrid::knownVolumeM3() const {
  const double r = geometry_.resolution();
  return static_cast<double>(counts_.known) * r * r * r;
}

void OccupancyGrid::addOverCube(PagedArray<std::uint16_t>& counts, VoxelAddress a, int half_width,
                                int delta) const {
  const Index3 c = geometry_.addressToIndex(a);
  const IndexBox box =
      IndexBox{c, Index3(c.array() + 1)}.inflated(half_width).intersected(geometry_.indexBounds());
  const Index3& dims = geometry_.dims();
  for (int x = box.min.x(); x < box.max.x(); ++x) {
    for (int y = box.min.y(); y < box.max.y(); ++y) {
      const std::size_t base = (static_cast<std::size_t>(x) * dims.y() + y) * dims.z();
      for (int z = box.min.z(); z < box.max.z(); ++z) {
        std::uint16_t& count = counts.ref(static_cast<VoxelAddress>(base + z));
        count = static_cast<std::uint16_t>(count + delta);
      }
    }
  }
}

void OccupancyGrid::changeInflation(VoxelAddress a, int delta) {
  addOverCube(inflation_count_, a, inflation_voxels_, delta);
}

void OccupancyGrid::updateInflation(VoxelAddress a, bool is_occupied, bool remember) {
  std::uint8_t& flags = obstacle_flags_.ref(a);
  if (is_occupied && !(flags & kInflating)) {
    flags |= kInflating;
    changeInflation(a, 1);
  } else if (!is_occupied && (flags & kInflating) && !remember) {
    flags &= static_cast<std::uint8_t>(~kInflating);
    changeInflation(a, -1);
  }
}

void OccupancyGrid::changeUnknownNear(VoxelAddress a, int delta) {
  addOverCube(unknown_near_count_, a, unknown_clearance_voxels_, delta);
}

void OccupancyGrid::setLogOdds(VoxelAddress a, float value, bool from_sensor) {
  float& current = log_odds_.ref(a);
  std::uint8_t& flags = obstacle_flags_.ref(a);
  // Confirmed: hit until the upper clamp (with the first-touch rule, hits in two frames).
  if (!from_sensor) {
    flags &= static_cast<std::uint8_t>(~kConfirmed);
  } else if (value >= l_max_) {
    flags |= kConfirmed;
  }
  const VoxelState before = stateAt(a);
  current = value;
  const VoxelState after = stateAt(a);
  // A direct write is exact: it also releases a remembered obstacle that stays not occupied.
  if (!from_sensor && after != VoxelState::kOccupied && (flags & kInflating)) {
    updateInflation(a, false, false);
  }
  if (before == after) return;
  if (!unknown_near_count_.empty() &&
      (before == VoxelState::kUnknown) != (after == VoxelState::kUnknown)) {
    changeUnknownNear(a, before == VoxelState::kUnknown ? -1 : 1);
  }
  const bool was_occupied = before == VoxelState::kOccupied;
  const bool is_occupied = after == VoxelState::kOccupied;
  if (was_occupied != is_occupied) {
    updateInflation(a, is_occupied, config_.remember_obstacles && (flags & kConfirmed));
  }
  if (!exploration_index_box_.contains(geometry_.addressToIndex(a))) return;
  auto bucket = [this](VoxelState s) -> std::int64_t* {
    switch (s) {
      case VoxelState::kFree:
        return &counts_.free;
      case VoxelState::kOccupied:
        return &counts_.occupied;
      default:
        return nullptr;
    }
  };
  if (std::int64_t* b = bucket(before)) --*b;
  if (std::int64_t* b = bucket(after)) ++*b;
  counts_.known = counts_.free + counts_.occupied;
}

void OccupancyGrid::applyUpdate(VoxelAddress a, bool hit) {
  const float old = log_odds_.get(a);
  float base = old;
  if (old == kUnknownLogOdds) base = config_.first_update_from_occupancy_threshold ? l_occ_ : 0.0f;
  const float value = std::clamp(base + (hit ? l_hit_ : l_miss_), l_min_, l_max_);
  if (value != old) setLogOdds(a, value, /*from_sensor=*/true);
}

void OccupancyGrid::setState(const Index3& i, VoxelState state) {
  if (!geometry_.contains(i)) {
    fail("OccupancyGrid::setState: index (", i.transpose(), ") is outside the map of (",
         geometry_.dims().transpose(), ") voxels");
  }
  const VoxelAddress a = geometry_.indexToAddress(i);
  switch (state) {
    case VoxelState::kFree:
      setLogOdds(a, l_min_, /*from_sensor=*/false);
      return;
    case VoxelState::kOccupied:
      setLogOdds(a, l_max_, /*from_sensor=*/false);
      return;
    case VoxelState::kUnknown:
      setLogOdds(a, kUnknownLogOdds, /*from_sensor=*/false);
      return;
    case VoxelState::kOutside:
      break;
  }
  fail("OccupancyGrid::setState: state must be free, occupied or unknown, got ", toString(state));
}

void OccupancyGrid::checkDepthFrame(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                                    const Transform& T_W_C) {
  if (depth.empty()) fail("OccupancyGrid::integrateDepth: depth image is empty");
  intrinsics.validate();
  if (!depth.sameShape(intrinsics.width, intrinsics.height)) {
    fail("OccupancyGrid::integrateDepth: depth image is ", depth.width(), " x ", depth.height(),
         " px but the intrinsics are ", intrinsics.width, " x ", intrinsics.height, " px");
  }
  if (!T_W_C.matrix().allFinite()) fail("OccupancyGrid::integrateDepth: T_W_C is not finite");
  const Mat3 R_W_C = T_W_C.linear();
  if (!(R_W_C.transpose() * R_W_C).isIdentity(1e-6)) {
    fail("OccupancyGrid::integrateDepth: the rotation of T_W_C is not orthonormal");
  }
}

void OccupancyGrid::beginFrame() {
  if (frame_ >= kMaxFrame) {
    stamp_.forEachPage([](std::int64_t, std::int64_t count, std::uint32_t* values) {
      std::fill(values, values + count, 0u);
    });
    frame_ = 0;
  }
  ++frame_;
  touched_.clear();
}

void OccupancyGrid::touch(VoxelAddress a, bool hit) {
  std::uint32_t& s = stamp_.ref(a);
  if ((s >> 2) != frame_) {
    s = (frame_ << 2) | (hit ? kStampHit : 0u);
    touched_.push_back(a);
  } else if (hit) {
    s |= kStampHit;
  }
}

bool OccupancyGrid::pixelRayEnd(float d, double ray_len_sq, const Vec3& ray_g, const Vec3& camera_g,
                                const AlignedBox& grid_box, Vec3& start_g, Vec3& end_g, bool& hit) {
  const double max_len = config_.max_ray_length_m;
  double scale;  // end point = camera + scale * ray (scale = depth for hits)
  hit = true;
  if (d == std::numeric_limits<float>::infinity() ||
      (d == 0.0f && config_.zero_depth_is_no_return)) {
    if (!config_.clear_no_return) {
      ++stats_.pixels_skipped;
      return false;
    }
    scale = max_len / std::sqrt(ray_len_sq);
    hit = false;
  } else if (!(d >= config_.min_depth_m) || !std::isfinite(d)) {
    // NaN, -inf, negative and too close.
    ++stats_.pixels_skipped;
    return false;
  } else {
    scale = static_cast<double>(d);
    if (scale * scale * ray_len_sq > max_len * max_len) {
      scale = max_len / std::sqrt(ray_len_sq);
      hit = false;
    }
  }
  start_g = camera_g;
  end_g = camera_g + scale * ray_g;
  if (!grid_box.contains(end_g)) {
    if (!clipSegmentToBox(grid_box, start_g, end_g)) {
      ++stats_.pixels_skipped;
      return false;
    }
    start_g = camera_g;
    hit = false;
  }
  ++stats_.pixels_used;
  return true;
}

void OccupancyGrid::traverseRay(const Vec3& start_g, const Vec3& end_g,
                                const std::array<std::int64_t, 3>& strides) {
  ++stats_.rays_cast;
  VoxelRayIterator it(start_g, end_g);
  stats_.voxel_steps += it.remaining();
  const Index3& first = it.index();
  VoxelAddress a = first.x() * strides[0] + first.y() * strides[1] + first.z();
  while (!it.atEnd()) {
    touch(a, false);
    it.next();
    // Follow the address along the traversal instead of recomputing it from the index.
    const int axis = it.lastAxis();
    a += it.stepSign(axis) * strides[static_cast<std::size_t>(axis)];
  }
}

IndexBox OccupancyGrid::integrateDepth(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                                       const Transform& T_W_C) {
  stats_ = IntegrationStats{};
  checkDepthFrame(depth, intrinsics, T_W_C);
  const Vec3 camera_W = T_W_C.translation();
  if (!geometry_.contains(camera_W)) {
    stats_.camera_outside_map = true;
    return {};
  }
  beginFrame();

  const double inv_res = 1.0 / geometry_.resolution();
  const Index3 dims = geometry_.dims();
  const std::int64_t stride_x = static_cast<std::int64_t>(dims.y()) * dims.z();
  const std::int64_t stride_y = dims.z();
  const std::array<std::int64_t, 3> strides{stride_x, stride_y, 1};
  auto addressOf = [&](const Index3& i) -> VoxelAddress {
    return i.x() * stride_x + i.y() * stride_y + i.z();
  };
  // Map box in grid units, shrunk a little so clipped end points floor into the map.
  const Vec3 grid_max = dims.cast<double>().array() - 1e-6;
  const AlignedBox grid_box{Vec3::Constant(1e-6), grid_max};

  const Vec3 camera_g = (camera_W - geometry_.origin()) * inv_res;
  IndexBox box;
  box.extend(camera_g.array().floor().cast<int>());

  const int skip = config_.pixel_skip;
  const bool deduplicate = config_.deduplicate_rays;
  const int margin = config_.border_margin_px;
  const int width = depth.width();
  const int height = depth.height();
  // The camera->world rotation in grid units: p_g = A * p_C + camera_g.
  const Mat3 A = T_W_C.linear() * inv_res;

  // Pixel rays: ray_C(u, v) = (x_u, y_v, 1); in grid units A * ray_C = A.col(0) x_u + A.col(1) y_v
  // + A.col(2), split into a per-column and a per-row term (no division in the pixel loop).
  column_x_.clear();
  for (int u = 0; u < width; ++u) column_x_.push_back((u - intrinsics.cx) / intrinsics.fx);
  VoxelAddress last_end_address = -1;  // end voxel of the previous used pixel and its hit flag
  bool last_end_hit = false;
  for (int v = margin; v < height - margin; v += skip) {
    const float* row = depth.data() + static_cast<std::size_t>(v) * width;
    const double y = (v - intrinsics.cy) / intrinsics.fy;
    const Vec3 row_term = A.col(1) * y + A.col(2);
    for (int u = margin; u < width - margin; u += skip) {
      const double x = column_x_[static_cast<std::size_t>(u)];
      const double ray_len_sq = x * x + y * y + 1.0;
      const Vec3 ray_g = A.col(0) * x + row_term;  // A * ray_C
      Vec3 start_g, end_g;
      bool hit;
      if (!pixelRayEnd(row[u], ray_len_sq, ray_g, camera_g, grid_box, start_g, end_g, hit)) {
        continue;
      }
      // end_g lies in grid_box (all coordinates > 0), so truncation is floor.
      const Index3 end_index(static_cast<int>(end_g.x()), static_cast<int>(end_g.y()),
                             static_cast<int>(end_g.z()));
      const VoxelAddress end_address = addressOf(end_index);
      // Neighbouring pixels often end in the same voxel: nothing new unless a hit upgrades it.
      if (deduplicate && end_address == last_end_address && (last_end_hit || !hit)) continue;
      last_end_address = end_address;
      last_end_hit = hit;  // conservative: an earlier hit of this voxel may be missed here
      touch(end_address, hit);
      std::uint32_t& end_stamp = stamp_.ref(end_address);
      if (deduplicate && (end_stamp & kStampCast))
        continue;  // same frame (touch() just refreshed the stamp)
      end_stamp |= kStampCast;
      box.extend(end_index);
      traverseRay(start_g, end_g, strides);
    }
  }
  applyTouchedVoxels();
  return box;
}

void OccupancyGrid::applyTouchedVoxels() {
  for (const VoxelAddress a : touched_) {
    const bool hit = (stamp_.get(a) & kStampHit) != 0;
    stats_.hit_voxels += hit ? 1 : 0;
    applyUpdate(a, hit);
  }
  stats_.voxels_updated = static_cast<std::int64_t>(touched_.size());
}

RayCastResult OccupancyGrid::castRay(const Vec3& from_W, const Vec3& to_W, RayBlocking rule,
                                     bool check_end_voxel) const {
  RayCastResult result;
  auto blocks = [&](VoxelAddress a) {
    switch (rule) {
      case RayBlocking::kOccupiedOrUnknown:
        return stateAt(a) != VoxelState::kFree;
      case RayBlocking::kInflatedOrUnknown:
        return isInflatedOccupiedAt(a) || stateAt(a) == VoxelState::kUnknown;
      case RayBlocking::kOccupied:
        return stateAt(a) == VoxelState::kOccupied;
      case RayBlocking::kInflated:
        return isInflatedOccupiedAt(a);
    }
    return true;
  };
  if (!from_W.allFinite() || !to_W.allFinite()) {
    result.blocked = true;
    result.blocking_state = VoxelState::kOutside;
    return result;
  }
  const double inv_res = 1.0 / geometry_.resolution();
  const Vec3 start_g = (from_W - geometry_.origin()) * inv_res;
  const Vec3 end_g = (to_W - geometry_.origin()) * inv_res;
  const Index3 start_index = start_g.array().floor().cast<int>();
  if (!geometry_.contains(start_index)) {
    result.blocked = true;
    result.blocking_index = start_index;
    result.blocking_state = VoxelState::kOutside;
    return result;
  }
  const Index3 end_index = end_g.array().floor().cast<int>();
  const bool end_inside = geometry_.contains(end_index);
  if (end_inside) {
    // Both end voxels inside the map: every voxel of the segment lies in their index box, so no
    // voxel leaves the map and the address follows the steps (same voxels and result as below).
    const Index3& dims = geometry_.dims();
    const std::array<VoxelAddress, 3> strides = {static_cast<VoxelAddress>(dims.y()) * dims.z(),
                                                 dims.z(), 1};
    VoxelAddress a = geometry_.indexToAddress(start_index);
    for (VoxelRayIterator it(start_g, end_g);;) {
      if (it.atEnd() && !check_end_voxel) break;
      if (blocks(a)) {
        result.blocked = true;
        result.blocking_index = it.index();
        result.blocking_state = stateAt(a);
        return result;
      }
      it.next();
      if (it.done()) break;
      const int axis = it.lastAxis();
      a += it.stepSign(axis) * strides[static_cast<std::size_t>(axis)];
    }
    return result;
  }
  for (VoxelRayIterator it(start_g, end_g); !it.done(); it.next()) {
    const Index3 i = it.index();
    if (it.atEnd() && !check_end_voxel && end_inside) break;
    if (!geometry_.contains(i)) {
      result.blocked = true;
      result.blocking_index = i;
      result.blocking_state = VoxelState::kOutside;
      return result;
    }
    const VoxelAddress a = geometry_.indexToAddress(i);
    if (blocks(a)) {
      result.blocked = true;
      result.blocking_index = i;
      result.blocking_state = stateAt(a);
      return result;
    }
  }
  return result;
}

}  // namespace stem::map
