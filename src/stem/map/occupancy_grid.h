#pragma once
// Dense log-odds occupancy grid (FUEL's volumetric map, fuel_spec.md section 1, re-implemented):
// flat per-voxel arrays addressed by GridGeometry, depth-image integration by voxel traversal,
// incremental obstacle inflation and incremental known-voxel counts in the exploration box.
//
// Thread-safety: none; one grid is owned and driven by one thread (the planning loop).

#include <array>
#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/grid.h"
#include "stem/core/image.h"
#include "stem/core/paged_array.h"
#include "stem/core/types.h"

namespace stem::map {

/// Occupancy classification of one voxel. kOutside is returned for queries outside the map: it is
/// neither free, occupied nor unknown (callers treat it as "not traversable").
enum class VoxelState : std::uint8_t { kUnknown, kFree, kOccupied, kOutside };
std::string_view toString(VoxelState state);

/// Parameters of the occupancy grid and of depth integration. Defaults: FUEL's algorithm.xml
/// (fuel_spec.md 1.2) and STEM's sensing (skip 4, 3 m); stemOriginal() gives the original STEM
/// tuning.
struct OccupancyConfig {
  double resolution_m = 0.1;  ///< voxel edge [m], > 0
  double p_hit = 0.65;        ///< hit probability, in (0.5, 1)
  double p_miss = 0.35;       ///< miss probability, in (0, 0.5)
  double p_min = 0.12;        ///< lower clamp, in (0, p_occ)
  double p_max = 0.90;        ///< upper clamp, in (p_occ, 1)
  double p_occ = 0.80;        ///< occupied iff probability > p_occ
  /// FUEL's first-touch rule: the first update of an unknown voxel starts from logit(p_occ) instead
  /// of 0, so a single hit makes a voxel occupied and a single miss makes it free. False = start at
  /// 0.
  bool first_update_from_occupancy_threshold = true;
  double inflation_radius_m = 0.2;  ///< vehicle radius the obstacle inflation keeps clear [m]
  /// Voxels added to ceil(inflation_radius_m / resolution_m): a mapped surface may lie anywhere
  /// inside its voxel and the vehicle anywhere inside its own, so a clearance of one radius from
  /// the true surface needs one voxel more than the radius (issue 14). In [0, 5].
  int inflation_margin_voxels = 1;
  /// The exploration box's floor is ground: traversable voxels keep inflationVoxels() above it
  /// (a ground surface in the lower part of a voxel can be mapped free by grazing rays, with the
  /// layer below unknown, so no occupied voxel would hold the vehicle off it; docs/results.md).
  bool floor_is_solid = true;
  /// The exploration box's top is treated like its floor: traversable voxels keep
  /// inflationVoxels() below it. The box is the volume to explore and fly; above it the map is
  /// rarely observed, so a ceiling surface in the top layer, grazed from below and mapped free
  /// with the layer above it unknown, has no occupied voxel that would hold the vehicle off it
  /// (the floor's mechanism mirrored; the cave-gen ceiling contacts of issue 14).
  bool ceiling_is_solid = true;
  /// A confirmed obstacle (a voxel the rays took to the upper clamp p_max: with the first-touch
  /// rule, a hit in two frames) keeps its inflation (what paths and the collision check avoid)
  /// when later rays clear it; its occupancy state (frontiers, coverage) still follows the rays.
  /// Rays grazing a thin wall (2.8 cm inside a 10 cm voxel) pass through the voxels it fills a
  /// small part of and clear them, which let a vehicle fly into a wall it had mapped (issue 14).
  /// A voxel occupied by a single hit (a grazing return on a rough surface) is not remembered.
  /// Assumes a static world, like the rest of the map.
  bool remember_obstacles = true;
  /// Tracks, per voxel, the unknown voxels within unknownClearanceVoxels() (a cube), so executed
  /// paths can keep the vehicle radius from unknown space (isNearUnknownAt). Only occupied voxels
  /// inflate, so a surface hidden in unknown space can otherwise lie within the radius of a known
  /// free path (the cave-gen contact of issue 14). FUEL keeps this clearance as a cost: its
  /// distance field treats unknown as an obstacle (optimistic = false, fuel_spec.md 1.2).
  bool track_unknown_clearance = true;
  int pixel_skip = 4;             ///< use every n-th row and column, >= 1
  int border_margin_px = 2;       ///< pixels skipped on each image border, >= 0
  double min_depth_m = 0.2;       ///< depths (z along the optical axis) below are skipped
  double max_ray_length_m = 3.0;  ///< rays are truncated to this length; the truncated end is free
  /// Pixels without a return (+inf; and 0 when zero_depth_is_no_return) clear space along their
  /// ray up to max_ray_length_m.
  bool clear_no_return = true;
  /// FUEL reads depth 0 as "no return" (free up to the max range). stem's simulator, like a
  /// RealSense, reports 0 for surfaces closer than the near clip and for invalid pixels, where
  /// clearing 3 m of space would erase the obstacle right in front of the camera; so by default a
  /// 0 is skipped like any invalid depth. True restores FUEL's reading.
  bool zero_depth_is_no_return = false;
  /// FUEL's ray de-duplication: a ray whose end voxel already ended a traversed ray in this frame
  /// is not traversed again (its end voxel is still updated). Much faster for dense images; rays
  /// into the same end voxel may cross slightly different voxels, so a few voxels that only such a
  /// ray would cross stay untouched in that frame. False traverses every ray.
  bool deduplicate_rays = true;

  /// Throws stem::Error naming OccupancyConfig.<field>, its value and the accepted range.
  void validate() const;
  /// The original STEM tuning (stem_original.md 1.4): p_hit 0.68, p_miss 0.48, p_max 0.99,
  /// p_occ 0.70, max ray 3 m; remaining values as the defaults.
  static OccupancyConfig stemOriginal();

  float logOddsHit() const;
  float logOddsMiss() const;
  float logOddsMin() const;
  float logOddsMax() const;
  float logOddsOccupied() const;
  /// Inflation half-width in voxels: ceil(inflation_radius_m / resolution_m - 1e-9) +
  /// inflation_margin_voxels.
  int inflationVoxels() const;
  /// Half-width in voxels of the unknown-clearance cube: ceil(inflation_radius_m / resolution_m -
  /// 1e-9). A path voxel with no unknown voxel within it keeps every point of the path (anywhere
  /// in its voxel) at least inflation_radius_m from unknown space on some axis.
  int unknownClearanceVoxels() const;
};

/// Counters of one depth integration, for benchmarks and diagnostics.
struct IntegrationStats {
  std::int64_t pixels_used = 0;     ///< sampled pixels that produced a ray
  std::int64_t pixels_skipped = 0;  ///< sampled pixels skipped (NaN, negative, too close, ...)
  std::int64_t rays_cast = 0;    ///< rays traversed (rays ending in an already cast voxel are not)
  std::int64_t voxel_steps = 0;  ///< voxels visited by all traversals
  std::int64_t voxels_updated = 0;  ///< distinct voxels updated (= one update each)
  std::int64_t hit_voxels = 0;      ///< of which updated as hits
  bool camera_outside_map = false;  ///< frame ignored because the camera is outside the map
};

/// Counts of voxels in the exploration box, maintained incrementally.
struct ExplorationCounts {
  std::int64_t total = 0;  ///< voxels of the exploration index box
  std::int64_t known = 0;  ///< free + occupied
  std::int64_t free = 0;
  std::int64_t occupied = 0;
};

/// Which voxels stop OccupancyGrid::castRay. Voxels outside the map always block.
enum class RayBlocking : std::uint8_t {
  kOccupiedOrUnknown,  ///< visibility through known free space only (plain occupancy)
  kInflatedOrUnknown,  ///< as FUEL's viewpoint visibility: inflated-occupied or unknown blocks
  kOccupied,           ///< only occupied voxels block (unknown is transparent)
  kInflated,           ///< only inflated-occupied voxels block (optimistic path checks)
};

/// Answer of OccupancyGrid::castRay.
struct RayCastResult {
  bool blocked = false;
  Index3 blocking_index = Index3::Zero();         ///< first blocking voxel (when blocked)
  VoxelState blocking_state = VoxelState::kFree;  ///< its state (kOutside when it left the map)
};

/// Dense occupancy grid over `map_bounds` (all voxels start unknown). The exploration box is a
/// sub-box of the map used for counts and by planners to confine frontiers and viewpoints; the
/// whole map receives sensor updates.
class OccupancyGrid {
 public:
  /// Validates the config; throws stem::Error for invalid bounds or an exploration box that is
  /// invalid or not inside the map bounds.
  OccupancyGrid(const OccupancyConfig& config, const AlignedBox& map_bounds,
                const AlignedBox& exploration_box);

  const OccupancyConfig& config() const { return config_; }
  const GridGeometry& geometry() const { return geometry_; }
  /// Exploration box as given [m] and as voxel index box (voxels overlapping it, clipped to the
  /// map).
  const AlignedBox& explorationBox() const { return exploration_box_; }
  const IndexBox& explorationIndexBox() const { return exploration_index_box_; }
  bool inExplorationBox(const Index3& i) const { return exploration_index_box_.contains(i); }
  /// True when voxel i lies in the map, more than inflationVoxels() from its border, (with
  /// floor_is_solid) at least inflationVoxels() above the exploration box's floor and (with
  /// ceiling_is_solid) at least inflationVoxels() below the exploration box's top. Space
  /// beyond the map is never observed, so a vehicle of the inflation radius keeps this far from it
  /// (as from an obstacle it cannot see).
  bool clearOfMapBorder(const Index3& i) const { return border_clear_index_box_.contains(i); }

  /// Integrates one depth image taken at camera pose T_W_C (C optical frame) and returns the update
  /// box: the index box of every voxel touched in this frame (possibly empty). Voxels whose
  /// inflated state changed lie in updateBox.inflated(config().inflationVoxels()) clipped to the
  /// map. Rules (per sampled pixel (u, v), u, v = margin, margin + skip, ... < size - margin):
  ///  * depth NaN, -inf or negative: pixel skipped; 0 < depth < min_depth_m: skipped;
  ///  * depth +inf ("no return", and 0 if zero_depth_is_no_return): free ray of max_ray_length_m
  ///  if clear_no_return, else skipped; a 0 is otherwise skipped;
  ///  * otherwise the point (pixelRay(u, v) * depth) is a hit; if its distance from the camera
  ///  exceeds
  ///    max_ray_length_m the ray is truncated there and its end voxel is free;
  ///  * rays leaving the map are clipped at the map border and their end voxel is free;
  ///  * every voxel touched in the frame receives exactly one update: a hit if any ray ended in it
  ///  as
  ///    a hit, otherwise a miss (the camera voxel included); with deduplicate_rays, rays ending in
  ///    a voxel already used as the end of a traversed ray this frame are not traversed again.
  /// Throws stem::Error for an empty depth image, a size different from the intrinsics, invalid
  /// intrinsics (e.g. zero focal length) or a non-finite pose. A camera outside the map ignores the
  /// frame (empty box, lastIntegrationStats().camera_outside_map = true).
  /// Work is proportional to the rays and touched voxels, never to the map size.
  IndexBox integrateDepth(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                          const Transform& T_W_C);
  /// Counters of the last integrateDepth call.
  const IntegrationStats& lastIntegrationStats() const { return stats_; }

  // ---- Per-voxel queries. Index/address variants require the voxel to be in the map except
  // state(), which returns kOutside; position variants return kOutside / false outside the map.
  VoxelState state(const Index3& i) const {
    return geometry_.contains(i) ? stateAt(geometry_.indexToAddress(i)) : VoxelState::kOutside;
  }
  VoxelState state(const Vec3& p_W) const {
    return geometry_.contains(p_W) ? state(geometry_.positionToIndex(p_W)) : VoxelState::kOutside;
  }
  /// Address must be valid (asserted).
  VoxelState stateAt(VoxelAddress a) const {
    STEM_ASSERT(a >= 0 && a < geometry_.numVoxels(), "voxel address outside the map");
    const float v = log_odds_.get(a);
    if (v == kUnknownLogOdds) return VoxelState::kUnknown;
    return v > l_occ_ ? VoxelState::kOccupied : VoxelState::kFree;
  }
  bool isOccupied(const Index3& i) const { return state(i) == VoxelState::kOccupied; }
  bool isFree(const Index3& i) const { return state(i) == VoxelState::kFree; }
  bool isUnknown(const Index3& i) const { return state(i) == VoxelState::kUnknown; }
  bool isOccupiedAt(VoxelAddress a) const { return stateAt(a) == VoxelState::kOccupied; }
  bool isFreeAt(VoxelAddress a) const { return stateAt(a) == VoxelState::kFree; }
  bool isUnknownAt(VoxelAddress a) const { return stateAt(a) == VoxelState::kUnknown; }
  bool isOccupied(const Vec3& p_W) const { return state(p_W) == VoxelState::kOccupied; }
  bool isFree(const Vec3& p_W) const { return state(p_W) == VoxelState::kFree; }
  bool isUnknown(const Vec3& p_W) const { return state(p_W) == VoxelState::kUnknown; }
  /// Inflated occupancy: an occupied voxel lies within inflationVoxels() on every axis (a cube).
  /// Outside the map: false (check state() for kOutside).
  bool isInflatedOccupied(const Index3& i) const {
    return geometry_.contains(i) && isInflatedOccupiedAt(geometry_.indexToAddress(i));
  }
  bool isInflatedOccupied(const Vec3& p_W) const {
    return geometry_.contains(p_W) && isInflatedOccupied(geometry_.positionToIndex(p_W));
  }
  bool isInflatedOccupiedAt(VoxelAddress a) const {
    STEM_ASSERT(a >= 0 && a < geometry_.numVoxels(), "voxel address outside the map");
    return inflation_count_.get(a) > 0;
  }
  /// True when an unknown voxel of the map lies within unknownClearanceVoxels() on every axis
  /// (a cube; voxels beyond the map do not count, clearOfMapBorder keeps paths off them). Always
  /// false when track_unknown_clearance is off.
  bool isNearUnknownAt(VoxelAddress a) const {
    STEM_ASSERT(a >= 0 && a < geometry_.numVoxels(), "voxel address outside the map");
    return !unknown_near_count_.empty() && unknown_near_count_.get(a) > 0;
  }
  /// Log-odds of a voxel; kUnknownLogOdds (-inf) when unknown.
  float logOddsAt(VoxelAddress a) const { return log_odds_.get(a); }
  static constexpr float kUnknownLogOdds = -std::numeric_limits<float>::infinity();

  /// Casts the segment from_W -> to_W through the grid and reports the first voxel that blocks it
  /// under `rule` (voxels outside the map always block). The start voxel is checked; the end voxel
  /// is checked unless check_end_voxel is false (e.g. when casting to an occupied target surface).
  RayCastResult castRay(const Vec3& from_W, const Vec3& to_W,
                        RayBlocking rule = RayBlocking::kOccupiedOrUnknown,
                        bool check_end_voxel = true) const;
  /// !castRay(...).blocked.
  bool isSegmentClear(const Vec3& from_W, const Vec3& to_W,
                      RayBlocking rule = RayBlocking::kOccupiedOrUnknown,
                      bool check_end_voxel = true) const {
    return !castRay(from_W, to_W, rule, check_end_voxel).blocked;
  }

  /// Counts of the exploration index box (O(1)).
  const ExplorationCounts& explorationCounts() const { return counts_; }
  /// Known volume of the exploration box [m^3].
  double knownVolumeM3() const;
  /// Bytes held by the per-voxel arrays (pages written so far and their page tables).
  std::size_t voxelMemoryBytes() const {
    return log_odds_.memoryBytes() + inflation_count_.memoryBytes() +
           unknown_near_count_.memoryBytes() + obstacle_flags_.memoryBytes() + stamp_.memoryBytes();
  }

  /// Forces a voxel to free (log-odds p_min) or occupied (p_max) or back to unknown, keeping counts
  /// and inflation consistent (an exact write: no obstacle memory, remember_obstacles is for the
  /// rays). For tests, priors and hand-made maps. Throws for an index outside
  /// the map or kOutside.
  void setState(const Index3& i, VoxelState state);

 private:
  /// integrateDepth's input checks; throws stem::Error naming what is wrong.
  static void checkDepthFrame(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                              const Transform& T_W_C);
  /// Starts a frame: a new stamp (stamps reset when the counter would overflow), no voxel touched.
  void beginFrame();
  /// Marks a voxel as touched in this frame, as a hit when `hit`.
  void touch(VoxelAddress a, bool hit);
  /// The ray of one pixel with depth d [m] in grid units (ray_g = A * ray_C, ray_len_sq =
  /// |ray_C|^2): start and end point, `hit` false for no-return, clipped or beyond-range rays.
  /// False when the pixel is not used (counted in stats_).
  bool pixelRayEnd(float d, double ray_len_sq, const Vec3& ray_g, const Vec3& camera_g,
                   const AlignedBox& grid_box, Vec3& start_g, Vec3& end_g, bool& hit);
  /// Touches every voxel the segment start_g -> end_g (grid units) passes before its end voxel
  /// (strides: address steps along x, y, z).
  void traverseRay(const Vec3& start_g, const Vec3& end_g,
                   const std::array<std::int64_t, 3>& strides);
  /// Applies the frame's hits and misses to the touched voxels.
  void applyTouchedVoxels();
  void applyUpdate(VoxelAddress a, bool hit);
  /// Sets a voxel's log-odds and keeps counts and inflation. from_sensor: an update of the rays
  /// (obstacle memory applies, OccupancyConfig::remember_obstacles); else a direct write
  /// (setState).
  void setLogOdds(VoxelAddress a, float value, bool from_sensor);
  /// Adds delta to counts[v] for every map voxel v within half_width voxels of a (a cube).
  void addOverCube(PagedArray<std::uint16_t>& counts, VoxelAddress a, int half_width,
                   int delta) const;
  void changeInflation(VoxelAddress a, int delta);
  /// Adds delta to the unknown-near count of every voxel within unknownClearanceVoxels() of a.
  void changeUnknownNear(VoxelAddress a, int delta);
  /// Inflation bookkeeping of a voxel whose occupied classification changed; with `remember` a
  /// voxel leaving occupied keeps its inflation.
  void updateInflation(VoxelAddress a, bool is_occupied, bool remember);

  OccupancyConfig config_;
  GridGeometry geometry_;
  AlignedBox exploration_box_;
  IndexBox exploration_index_box_;
  IndexBox border_clear_index_box_;
  float l_hit_ = 0, l_miss_ = 0, l_min_ = 0, l_max_ = 0, l_occ_ = 0;
  int inflation_voxels_ = 0;

  // Per-voxel state in pages allocated on the first write (memory grows with the explored volume).
  PagedArray<float> log_odds_;                 ///< per voxel; kUnknownLogOdds when never updated
  PagedArray<std::uint16_t> inflation_count_;  ///< occupied voxels within the inflation cube
  int unknown_clearance_voxels_ = 0;
  /// Unknown voxels within the unknown-clearance cube (empty when not tracked).
  PagedArray<std::uint16_t> unknown_near_count_;
  /// Per voxel: kInflating while it adds its inflation, kConfirmed once the rays took it to the
  /// upper clamp (OccupancyConfig::remember_obstacles).
  static constexpr std::uint8_t kInflating = 1, kConfirmed = 2;
  PagedArray<std::uint8_t> obstacle_flags_;
  /// Per-voxel frame stamp: (frame << 2) | kStampHit | kStampCast, so per-frame marks need no
  /// clearing.
  PagedArray<std::uint32_t> stamp_;
  std::uint32_t frame_ = 0;
  std::vector<VoxelAddress> touched_;  ///< voxels touched in the current frame (reused buffer)
  std::vector<double> column_x_;       ///< per-column ray slope (u - cx) / fx (reused buffer)
  ExplorationCounts counts_;
  IntegrationStats stats_;
};

}  // namespace stem::map
