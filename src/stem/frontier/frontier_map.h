#pragma once
// Frontier information structure (FUEL's frontier finder, fuel_spec.md sections 2-3,
// re-implemented): incremental detection of frontier voxels, 26-connected clustering, PCA
// splitting, viewpoint sampling in cylindrical coordinates around each cluster with a
// coverage-maximising yaw, and the ray-cast visibility test through known free space.
//
// Definitions (stem's, stated where they differ from FUEL):
//  * Frontier voxel: known FREE, at least one of its 6 face neighbours UNKNOWN (neighbours outside
//  the
//    map do not count), inside the exploration index box and with centre z >= min_height_m.
//  * Component: a 26-connected set of frontier voxels, grown from a seed. Under the default
//    FrontierUpdate::kLocal (FUEL's rule, fuel_spec.md 2.3, with one change) once split each piece
//    is a component of its own: a piece with a voxel that stops being a frontier is removed alone
//    and the voxels around it re-grown. FUEL grows only over voxels no piece holds, which leaves
//    small fragments beside old pieces; here growth also absorbs the touching pieces that reach
//    within split_threshold_m of the update region, and re-splits them with the new voxels. The
//    work is bounded by the update region and the pieces next to it. Under kExact components are
//    maximal and the structure is always the one a full recomputation on the same map gives: a
//    component is dissolved and re-grown whenever one of its voxels stops being a frontier or a
//    new frontier voxel touches it. Both rules keep the set of frontier voxels exact (unlike FUEL,
//    cells of components below F_min are not flagged forever).
//  * Cluster: a piece of a component with >= F_min voxels after recursive PCA splitting. Clusters
//    are value types with stable ids (never reused); a cluster's voxels and viewpoints never change
//    during its lifetime: it is removed and new clusters are added. When a component is re-grown,
//    pieces with exactly the voxels of a previous cluster are that cluster again (same id and
//    viewpoints, reported neither added nor removed), so only changed pieces get new viewpoints.
//  * Viewpoints are sampled once, when the cluster is created (FUEL), or again on request
//    (resampleViewpoints). A cluster without any viewpoint covering >= I_min cells is dormant.
//
// Thread-safety: none; one FrontierMap is driven by one thread together with its
// map::OccupancyGrid.

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/grid.h"
#include "stem/core/paged_array.h"
#include "stem/core/types.h"
#include "stem/map/occupancy_grid.h"

namespace stem::frontier {

/// How the yaw of a viewpoint candidate is chosen.
enum class YawRule : std::uint8_t {
  /// Search over yaw (step yaw_search_step_rad, plus the mean-bearing yaw) for the maximum covered
  /// count; ties keep the mean-bearing yaw, so it never covers fewer cells than kMeanBearing.
  kCoverageSearch,
  /// FUEL's rule (fuel_spec.md 2.8): mean signed angle to the coverage cells relative to the first.
  kMeanBearing,
};
std::string_view toString(YawRule rule);
/// "coverage_search" / "mean_bearing"; throws stem::Error naming `where` otherwise.
YawRule parseYawRule(std::string_view name, std::string_view where = "FrontierConfig.yaw_rule");

/// How an update rebuilds the clusters around the changed voxels. Both keep the set of frontier
/// voxels exact; they differ in how it is partitioned.
enum class FrontierUpdate : std::uint8_t {
  /// FUEL's rule (fuel_spec.md 2.3): a cluster with a voxel that stopped being a frontier is
  /// removed alone; new clusters grow only over frontier voxels no cluster holds. The work is
  /// bounded by the update box and the clusters it touches, whatever the size of the frontier.
  kLocal,
  /// Components stay maximal 26-connected sets: a changed component is re-grown and re-split as a
  /// whole, so the clusters equal a full recomputation's. The work grows with the component, which
  /// on large open maps (one frontier sheet) is most of the frontier.
  kExact,
};
std::string_view toString(FrontierUpdate rule);
/// "local" / "exact"; throws stem::Error naming `where` otherwise.
FrontierUpdate parseFrontierUpdate(std::string_view name,
                                   std::string_view where = "FrontierConfig.update");

/// Parameters. Defaults: the original STEM values (stem_original.md 3.1) where they exist, else
/// FUEL.
struct FrontierConfig {
  /// F_min (paper notation): keep clusters with size >= F_min voxels. FUEL keeps size >
  /// cluster_min, i.e. FUEL's cluster_min = c equals F_min = c + 1; STEM's F_min = 0 (and 1) keep
  /// every cluster. The size test applies to components before splitting; split pieces may be
  /// smaller (FUEL).
  int min_cluster_size = 0;
  /// Frontier voxels need centre z >= this [m, world]. FUEL uses 0.4 m, STEM 0.01 m. Default 0.1 m:
  /// in the 1.5 m high earthquake scene 0.4 m would discard a quarter of the height; 0.1 m only
  /// drops the first voxel layer above a ground at z = 0 (ground-hugging noise).
  double min_height_m = 0.1;
  /// Split a cluster while any coverage cell is horizontally farther than this from its centroid
  /// [m] (FUEL 2.0, original STEM 1.5).
  double split_threshold_m = 1.5;
  /// Down-sampling of the coverage cells: one representative frontier voxel (the member nearest the
  /// bin centroid) per leaf^3 bin aligned to world multiples of the leaf. FUEL and the original
  /// STEM: on, 0.3 m; STEM's FUEL-complete baseline: off (every voxel counts).
  bool downsample = true;
  double downsample_leaf_m = 0.3;  ///< > 0
  /// Viewpoint rings: radii min, min + d, ..., max with d = (max - min) / radius_steps [m].
  /// FUEL 1.5-2.5 m, 3 steps (4 rings); original STEM 0.75-1.75 m, 3 steps.
  double viewpoint_min_radius_m = 0.75;
  double viewpoint_max_radius_m = 1.75;
  int viewpoint_radius_steps = 3;  ///< >= 0 (0 = one ring at the min radius)
  /// Angular step of the candidates on a ring (-pi, -pi + step, ... < pi) [rad]; FUEL 15 deg.
  double viewpoint_angle_step_rad = 15.0 * kPi / 180.0;
  /// Candidates need no UNKNOWN (or out-of-map) voxel within floor(clearance / resolution) voxels
  /// in x and y (FUEL's 5 x 5 probe for 0.21 m) [m].
  double viewpoint_clearance_m = 0.21;
  /// ... and within max(1, floor(clearance_z / resolution)) voxels in z [m]. FUEL probes 1 voxel
  /// (0.1 m), less than the vehicle radius: a viewpoint above an unseen floor could then put the
  /// vehicle into it (a cave-gen contact, issue 13). 0.21 m keeps the 0.2 m vehicle's body clear
  /// of unknown space at the viewpoint in every direction; the default of every method.
  double viewpoint_clearance_z_m = 0.21;
  /// A ring candidate that fails the tests is moved up, then down, by 1, 2, ... voxels up to this
  /// [m], and the first position that passes is taken (0 = FUEL: candidates stay at the
  /// centroid's height). Keeps a low cluster (a pocket near the floor) coverable under the
  /// stricter vertical clearance.
  double viewpoint_height_search_m = 0.2;
  /// I_min: keep viewpoints covering >= this many coverage cells (FUEL keeps > min_visib_num).
  int min_coverage = 10;
  /// Keep at most this many viewpoints per cluster, best first (FUEL's top_view_num 15).
  int max_viewpoints_per_cluster = 15;
  YawRule yaw_rule = YawRule::kCoverageSearch;
  FrontierUpdate update = FrontierUpdate::kLocal;
  double yaw_search_step_rad = 5.0 * kPi / 180.0;  ///< in (0, pi]
  /// Camera of the coverage model: level, at the viewpoint position, looking along body +x. Its
  /// max_range_m (3 m) is the coverage range.
  CameraIntrinsics camera;

  /// Throws stem::Error naming FrontierConfig.<field>, the value and the accepted range.
  void validate() const;
  /// FUEL's shipped values (fuel_spec.md 7): F_min 101, min height 0.4, split 2.0, rings 1.5-2.5,
  /// I_min 16, mean-bearing yaw, camera max range 4.5 m.
  static FrontierConfig fuel();
};

using ClusterId = std::int64_t;
using ViewpointId = std::int64_t;
inline constexpr ClusterId kNoCluster = -1;

/// A viewpoint: body/camera position and yaw, and the coverage cells of its cluster it sees.
struct Viewpoint {
  ViewpointId id = -1;  ///< unique over the FrontierMap's lifetime
  Vec3 position_W = Vec3::Zero();
  double yaw_rad = 0.0;  ///< in (-pi, pi]
  /// Coverage cells (addresses of frontier voxels of the cluster) visible from this pose,
  /// ascending.
  std::vector<VoxelAddress> covered;
  int coverage() const { return static_cast<int>(covered.size()); }
};

/// One frontier cluster (a value type; see the file comment for its lifetime).
struct FrontierCluster {
  ClusterId id = kNoCluster;  ///< stable, unique, increasing in creation order
  /// Id of the 26-connected component it was split from (updated when that component is re-grown
  /// into a new component that contains this same piece).
  std::int64_t component = -1;
  std::vector<VoxelAddress> voxels;  ///< member frontier voxels, ascending addresses
  /// Coverage cells: the down-sampled representatives (a subset of voxels) or all voxels,
  /// ascending.
  std::vector<VoxelAddress> coverage_cells;
  Vec3 centroid_W = Vec3::Zero();     ///< mean of the voxel centres [m]
  IndexBox index_box;                 ///< bounding index box of the voxels (half-open)
  AlignedBox box_W;                   ///< bounding box of the voxels' extents [m]
  std::vector<Viewpoint> viewpoints;  ///< coverage >= I_min, sorted best first, at most top-k
  bool dormant() const { return viewpoints.empty(); }
};

/// Counters of the last update, for benchmarks and diagnostics.
struct FrontierUpdateStats {
  std::int64_t scanned_voxels = 0;  ///< voxels of the search region tested for new frontiers
  std::int64_t grown_voxels = 0;    ///< voxels assigned to re-grown components
  int dissolved_components = 0;
  int new_components = 0;
  int clusters_added = 0;
  int clusters_removed = 0;
  int clusters_kept = 0;          ///< pieces of re-grown components identical to a cluster
  int candidates_tested = 0;      ///< viewpoint candidates sampled
  int candidates_admissible = 0;  ///< ... passing the box / obstacle / clearance tests
  std::int64_t rays_cast = 0;     ///< visibility rays
};

/// True when voxel `i` is a frontier voxel of `grid` under the definition above (any index: outside
/// the map or the exploration box gives false).
bool isFrontierVoxel(const map::OccupancyGrid& grid, const Index3& i, double min_height_m);

/// True when voxel `voxel` (an address of `grid`) is visible from a level camera at position_W with
/// yaw_rad (looking along body +x): its centre is inside the frustum of `camera` (projects into the
/// image with depth within [min_range_m, max_range_m]) and the segment camera -> voxel centre
/// crosses only known free, non-inflated voxels (both end voxels included,
/// map::RayBlocking::kInflatedOrUnknown).
bool isVoxelVisible(const map::OccupancyGrid& grid, const CameraIntrinsics& camera,
                    const Vec3& position_W, double yaw_rad, VoxelAddress voxel);
/// Same for many voxels: visible is resized to voxels.size(), visible[k] = 1 iff voxels[k] is
/// visible. Returns the number of visible voxels. This is the per-voxel visibility the semantic
/// gain weighs.
int visibleVoxels(const map::OccupancyGrid& grid, const CameraIntrinsics& camera,
                  const Vec3& position_W, double yaw_rad, std::span<const VoxelAddress> voxels,
                  std::vector<std::uint8_t>& visible);
/// Frustum part of the test only (no ray cast), for a point p_W.
bool isInLevelFrustum(const CameraIntrinsics& camera, const Vec3& position_W, double yaw_rad,
                      const Vec3& p_W);
/// FUEL's mean-bearing yaw (fuel_spec.md 2.8) from position_W to `points_W`; 0 for no points.
double meanBearingYaw(const Vec3& position_W, std::span<const Vec3> points_W);

/// The incremental frontier structure over one map::OccupancyGrid.
class FrontierMap {
 public:
  /// Validates the config. The per-voxel owner array is paged (4 bytes per voxel written).
  FrontierMap(const FrontierConfig& config, const map::OccupancyGrid& grid);

  const FrontierConfig& config() const { return config_; }

  /// Incremental update after the map changed inside `update_box` (the union of the boxes returned
  /// by map::OccupancyGrid::integrateDepth since the last update; any index box, it is clipped).
  /// Work is bounded by the update box, the re-grown components and their viewpoints, never by the
  /// map. Throws stem::Error if `grid` has a different geometry than the one at construction.
  void update(const map::OccupancyGrid& grid, const IndexBox& update_box);
  /// Full recomputation (update over the whole exploration box). Under kExact the result equals
  /// the incremental structure of the same map; under kLocal the frontier voxels are the same and
  /// their partition may differ.
  void updateAll(const map::OccupancyGrid& grid) { update(grid, grid.explorationIndexBox()); }
  /// Re-samples the viewpoints of the given clusters on the current map (e.g. after their
  /// surroundings changed); each is replaced by a new cluster (new id, same voxels) and reported as
  /// removed + added. Unknown ids throw stem::Error.
  void resampleViewpoints(const map::OccupancyGrid& grid, std::span<const ClusterId> ids);

  /// Every cluster (active and dormant), ascending id.
  const std::vector<FrontierCluster>& clusters() const { return clusters_; }
  /// Cluster by id, nullptr when it does not exist (any more).
  const FrontierCluster* find(ClusterId id) const;
  /// True when cluster `id` does not exist, or when the map changed since the last update so that
  /// one of its voxels inside `update_box` is no longer a frontier voxel (the next update() will
  /// remove it). Cheap: reads only that cluster's voxels (FUEL's "frontier covered" test).
  bool isInvalidated(const map::OccupancyGrid& grid, ClusterId id,
                     const IndexBox& update_box) const;
  /// Clusters created / removed by the last update (or resampleViewpoints), ascending ids.
  const std::vector<ClusterId>& addedClusters() const { return added_; }
  const std::vector<ClusterId>& removedClusters() const { return removed_; }
  /// Cluster of a voxel (kNoCluster if it is not in a cluster: not a frontier, or in a component
  /// smaller than F_min).
  ClusterId clusterOf(VoxelAddress voxel) const;
  /// True when the voxel is a frontier voxel known to the structure (in a cluster or in a small
  /// component), as of the last update.
  bool isFrontier(VoxelAddress voxel) const;
  /// Bytes held by the per-voxel component owners (pages written so far and the page table).
  std::size_t voxelMemoryBytes() const { return owner_.memoryBytes(); }
  /// Number of frontier voxels (all components, including those below F_min).
  std::int64_t numFrontierVoxels() const { return num_frontier_voxels_; }
  /// Number of active (non-dormant) clusters.
  int numActiveClusters() const;
  const FrontierUpdateStats& lastStats() const { return stats_; }

  /// Samples viewpoints for a set of frontier voxels on `grid` (what a new cluster gets): the
  /// candidates of the rings around `centroid_W`, admissible ones scored on `coverage_cells`,
  /// >= I_min kept, sorted by coverage (ties: sampling order), top-k. Viewpoint ids are assigned.
  std::vector<Viewpoint> sampleViewpoints(const map::OccupancyGrid& grid, const Vec3& centroid_W,
                                          std::span<const VoxelAddress> coverage_cells);
  /// True when a candidate position passes the box, obstacle and unknown-clearance tests.
  bool isAdmissibleViewpoint(const map::OccupancyGrid& grid, const Vec3& position_W) const;
  /// `position_W` when admissible, else the first admissible position moved up, then down, by 1,
  /// 2, ... voxels within FrontierConfig::viewpoint_height_search_m; nullopt when none is.
  std::optional<Vec3> admissibleNear(const map::OccupancyGrid& grid, const Vec3& position_W) const;

 private:
  struct Component {
    std::int64_t id = -1;
    bool alive = false;
    IndexBox box;
    std::vector<VoxelAddress> voxels;
    std::vector<ClusterId> clusters;
  };

  FrontierCluster* findMutable(ClusterId id) {
    return const_cast<FrontierCluster*>(std::as_const(*this).find(id));
  }
  bool frontierAt(const map::OccupancyGrid& grid, VoxelAddress a, const Index3& i) const;
  void dissolve(int slot);
  void grow(const map::OccupancyGrid& grid, VoxelAddress seed);
  void buildClusters(const map::OccupancyGrid& grid, int slot);
  void splitInto(const map::OccupancyGrid& grid, std::vector<VoxelAddress> voxels,
                 std::int64_t component, std::vector<ClusterId>& ids, int depth);
  FrontierCluster makeCluster(std::vector<VoxelAddress> voxels) const;
  std::vector<VoxelAddress> downsampled(std::span<const VoxelAddress> voxels) const;
  int allocateSlot();

  FrontierConfig config_;
  GridGeometry geometry_;
  IndexBox frontier_box_;           ///< exploration index box limited to z >= min height
  PagedArray<std::int32_t> owner_;  ///< per voxel: component slot, -1 = none
  /// kLocal: a growing component absorbs the components it touches whose boxes meet absorb_box_,
  /// the update region grown by the split threshold (absorb_margin_voxels_).
  IndexBox absorb_box_;
  int absorb_margin_voxels_ = 0;
  std::vector<Component> components_;
  std::vector<int> free_slots_;
  std::vector<FrontierCluster> clusters_;  ///< ascending id
  std::vector<ClusterId> added_;
  std::vector<ClusterId> removed_;
  std::vector<VoxelAddress> seeds_;       ///< scratch
  std::vector<VoxelAddress> queue_;       ///< scratch
  std::vector<FrontierCluster> retired_;  ///< clusters dissolved in this update (may be revived)
  ClusterId next_cluster_id_ = 0;
  ViewpointId next_viewpoint_id_ = 0;
  std::int64_t next_component_id_ = 0;
  std::int64_t num_frontier_voxels_ = 0;
  FrontierUpdateStats stats_;
};

}  // namespace stem::frontier
