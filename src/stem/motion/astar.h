#pragma once
// Grid A* on the inflated occupancy grid (fuel_spec.md 4.3, re-implemented on the map's voxel
// lattice): 26-connected moves between voxel centres with Euclidean step costs and the 3-D octile
// heuristic (admissible and consistent: heuristic_weight = 1 gives shortest lattice paths).
// Diagonal moves may not cut corners: every voxel of the 2x2(x2) cube a move spans must be
// traversable, so each path segment (also from the exact start and to the exact goal) crosses
// traversable voxels only. AStarConfig::lattice_step > 1 searches a coarser lattice instead
// (FUEL's 0.4 m tour-cost search), for cost estimates.
//
// Buffers are reused between searches (an open-addressing table with generation stamps), so a
// search allocates nothing once warmed up and never touches memory proportional to the map.
// Thread-safety: one GridAStar per thread; the grid is only read.

#include <cstdint>
#include <string_view>
#include <vector>

#include "stem/core/grid.h"
#include "stem/core/types.h"
#include "stem/map/occupancy_grid.h"

namespace stem::motion {

/// How UNKNOWN voxels are treated by path searches and segment checks.
enum class UnknownPolicy : std::uint8_t {
  kBlocked,     ///< unknown space is not traversable (paths to execute)
  kOptimistic,  ///< unknown space is traversable (cost estimates, as FUEL's tour costs)
  /// As kBlocked, and a voxel within the vehicle radius of unknown space is not traversable
  /// either (map::OccupancyGrid::isNearUnknownAt): a surface hidden in unknown space stays clear.
  kClear,
};
std::string_view toString(UnknownPolicy policy);

struct AStarConfig {
  UnknownPolicy unknown = UnknownPolicy::kBlocked;
  /// f = g + w h. 1 = optimal lattice paths; larger values search greedier (FUEL's tour-cost
  /// instance uses 10000, its planning instance 1).
  double heuristic_weight = 1.0;
  /// Search budget: at most this many node expansions, then kBudgetExhausted (deterministic,
  /// unlike FUEL's 1 ms wall-time budget).
  std::int64_t max_expansions = 200000;
  /// Voxels outside the grid's exploration box are not traversable.
  bool confine_to_exploration_box = true;
  /// Return the straight segment when it is free under the same rules, without searching.
  bool straight_line_shortcut = true;
  /// When > 0, first search backwards from the goal with this many expansions: a goal in a small
  /// closed pocket (e.g. a free cell walled in by inflation) is then reported kNoPath after a few
  /// expansions instead of exhausting max_expansions, and a goal near the start is answered by the
  /// reversed path. Only when that budget runs out does the forward search run. 0 = off.
  std::int64_t goal_pocket_expansions = 0;
  /// Lattice step in voxels. 1: the map's lattice, no corner cutting (paths to execute). k > 1:
  /// a coarse lattice of k-voxel steps anchored at the start voxel, a step admissible when the k
  /// voxels along it are traversable (FUEL's tour-cost search: 0.4 m steps checked every 0.1 m;
  /// corners may be cut, so use it for estimates only). The goal is reached from a node within
  /// k - 1 voxels of it on every axis whose straight segment to the goal is traversable. When
  /// the coarse lattice is exhausted without the goal (a gap narrower than its spacing), the
  /// search is repeated on the map's lattice with the same budget. 1..8.
  int lattice_step = 1;

  /// Throws stem::Error naming AStarConfig.<field>.
  void validate() const;
};

enum class PathStatus : std::uint8_t {
  kSuccess,          ///< path found (by search or straight-line shortcut)
  kNoPath,           ///< the reachable region was exhausted without reaching the goal
  kBudgetExhausted,  ///< max_expansions reached before the goal
  kStartBlocked,     ///< start voxel not traversable (occupied, inflated, unknown under kBlocked)
  kGoalBlocked,      ///< goal voxel not traversable
  kOutsideMap,       ///< start or goal not finite, outside the map or (when confined) the box
};
std::string_view toString(PathStatus status);

struct PathResult {
  PathStatus status = PathStatus::kNoPath;
  /// World-frame polyline: the exact start, the centres of intermediate voxels, the exact goal
  /// (empty unless kSuccess; [start, goal] for the shortcut or when both share a voxel).
  std::vector<Vec3> path_W;
  double length_m = 0.0;        ///< polyline length of path_W (0 unless kSuccess)
  double lattice_cost_m = 0.0;  ///< lattice distance start voxel -> goal voxel (search only)
  bool straight_line = false;   ///< true when the shortcut answered
  std::int64_t expansions = 0;
  bool ok() const { return status == PathStatus::kSuccess; }
};

/// True when voxel i can be occupied by the vehicle: inside the map and clear of its border by the
/// inflation (map::OccupancyGrid::clearOfMapBorder), inside the exploration box when confined, not
/// inflated-occupied, known free unless unknown is optimistic, and (kClear) not near unknown.
bool isTraversable(const map::OccupancyGrid& grid, const Index3& i, UnknownPolicy unknown,
                   bool confine_to_exploration_box);
/// True when every voxel the segment crosses is traversable (Amanatides-Woo traversal).
bool isSegmentTraversable(const map::OccupancyGrid& grid, const Vec3& from_W, const Vec3& to_W,
                          UnknownPolicy unknown, bool confine_to_exploration_box);

class GridAStar {
 public:
  /// Validates the config.
  explicit GridAStar(const AStarConfig& config = {});
  const AStarConfig& config() const { return config_; }

  /// Shortest 26-connected path from start_W to goal_W. Never throws for bad positions: returns
  /// kOutsideMap / kStartBlocked / kGoalBlocked instead.
  PathResult search(const map::OccupancyGrid& grid, const Vec3& start_W, const Vec3& goal_W);
  /// As search(), with `unknown` instead of config().unknown.
  PathResult search(const map::OccupancyGrid& grid, const Vec3& start_W, const Vec3& goal_W,
                    UnknownPolicy unknown);
  /// Node expansions of every search so far (a monotonic counter for callers' budgets).
  std::int64_t totalExpansions() const { return total_expansions_; }

  /// Between beginBatch() and endBatch() the searches remember, per expanded node, lattice and
  /// unknown policy, which neighbours are traversable (the map lattice's 3x3x3 cells, the coarse
  /// lattice's admissible steps) and reuse that in the batch's later searches on the same grid (a
  /// search on another grid starts the memory afresh). The caller guarantees that the grid does
  /// not change during a batch. Results are exactly those of searches outside a batch; only the
  /// voxel reads are saved. Outside a batch nothing is remembered. See AStarBatch.
  void beginBatch();
  void endBatch();

 private:
  struct Node {
    VoxelAddress address;
    Index3 index;  ///< the voxel index of `address`
    double g;
    std::int32_t parent;
    bool closed;
  };
  struct Slot {
    VoxelAddress key;
    std::int32_t node;
    std::uint32_t generation;
  };
  struct Open {
    double f;
    std::int32_t node;
  };
  /// search() without adding to totalExpansions().
  PathResult searchUncounted(const map::OccupancyGrid& grid, const Vec3& start_W,
                             const Vec3& goal_W, UnknownPolicy unknown);
  /// A* over the lattice from start_W to goal_W (both checked traversable by search()).
  PathResult searchLattice(const map::OccupancyGrid& grid, const Vec3& start_W, const Vec3& goal_W,
                           UnknownPolicy unknown, std::int64_t max_expansions);
  /// As searchLattice() on the coarse lattice of config().lattice_step voxels.
  PathResult searchCoarseLattice(const map::OccupancyGrid& grid, const Vec3& start_W,
                                 const Vec3& goal_W, UnknownPolicy unknown,
                                 std::int64_t max_expansions);
  /// The lattice search of config(): coarse first with coarse_max_expansions (then the map's
  /// lattice with max_expansions when it finds no path), or the map's lattice.
  PathResult searchConfiguredLattice(const map::OccupancyGrid& grid, const Vec3& start_W,
                                     const Vec3& goal_W, UnknownPolicy unknown,
                                     std::int64_t max_expansions,
                                     std::int64_t coarse_max_expansions);
  /// The A* loop shared by both lattices: `reaches_goal(address, index)` ends it at a popped node,
  /// `expand(address, index, relax)` calls relax(voxel index, step length in voxels) for each
  /// admissible neighbour of an expanded node.
  template <class ReachesGoal, class Expand>
  PathResult searchWith(const GridGeometry& geom, const Vec3& start_W, const Vec3& goal_W,
                        std::int64_t max_expansions, const ReachesGoal& reaches_goal,
                        const Expand& expand);
  /// Clears the node table and the open list for a new search.
  void resetSearch();
  /// Start -> ... -> goal polyline of the search that reached node `reached` (length filled in).
  PathResult tracePath(const GridGeometry& geom, std::int32_t reached, const Vec3& start_W,
                       const Vec3& goal_W) const;
  /// Node of voxel `key` (its index `index`), inserted (g = 0, no parent, open) when new.
  std::int32_t findOrInsert(VoxelAddress key, const Index3& index, bool& inserted);
  void rehash(std::size_t capacity);
  /// The batch's neighbour mask under `key` (stepKey()): true and `mask` set when remembered.
  bool findSteps(std::uint64_t key, std::uint32_t& mask) const;
  void rememberSteps(std::uint64_t key, std::uint32_t mask);
  /// A node's neighbour mask under `key`: the batch's, else compute() (remembered in a batch).
  template <class Compute>
  std::uint32_t stepsOf(std::uint64_t key, const Compute& compute) {
    std::uint32_t mask = 0;
    if (batch_ && findSteps(key, mask)) return mask;
    mask = compute();
    if (batch_) rememberSteps(key, mask);
    return mask;
  }
  /// Key of a node's mask: its address, the unknown policy and the lattice (coarse or not).
  static std::uint64_t stepKey(VoxelAddress address, UnknownPolicy unknown, bool coarse) {
    return static_cast<std::uint64_t>(address) << 3 | static_cast<std::uint64_t>(unknown) << 1 |
           (coarse ? 1u : 0u);
  }
  /// Uses the batch memory for a search on `grid` (restarting it for another grid).
  void useBatchGrid(const map::OccupancyGrid& grid);
  /// Forgets every remembered mask (a new generation).
  void clearSteps();

  /// A remembered neighbour mask of a batch: one bit per 3x3x3 cell (map lattice) or per move
  /// (coarse lattice, NeighbourMove order).
  struct StepSlot {
    std::uint64_t key;
    std::uint32_t mask;
    std::uint32_t generation;
  };

  AStarConfig config_;
  std::vector<Node> nodes_;
  std::vector<Slot> table_;
  std::vector<Open> open_;
  std::uint32_t generation_ = 0;
  std::int64_t total_expansions_ = 0;
  bool batch_ = false;
  const map::OccupancyGrid* batch_grid_ = nullptr;  ///< grid of the remembered masks
  std::vector<StepSlot> steps_;                     ///< open addressing, power-of-two size
  std::size_t num_steps_ = 0;
  std::uint32_t steps_generation_ = 1;
};

/// Scope of a GridAStar batch (beginBatch() / endBatch()); a null pointer does nothing.
class AStarBatch {
 public:
  explicit AStarBatch(GridAStar* astar) : astar_(astar) {
    if (astar_ != nullptr) astar_->beginBatch();
  }
  ~AStarBatch() {
    if (astar_ != nullptr) astar_->endBatch();
  }
  AStarBatch(const AStarBatch&) = delete;
  AStarBatch& operator=(const AStarBatch&) = delete;

 private:
  GridAStar* astar_;
};

}  // namespace stem::motion
