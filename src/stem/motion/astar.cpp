#include "stem/motion/astar.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "stem/core/error.h"
#include "stem/map/raycast.h"

namespace stem::motion {

namespace {

constexpr double kSqrt2 = 1.41421356237309504880;
constexpr double kSqrt3 = 1.73205080756887729353;

/// 3-D octile distance in voxels (exact lattice distance without obstacles).
double octile(const Index3& a, const Index3& b) {
  const int x = std::abs(a.x() - b.x());
  const int y = std::abs(a.y() - b.y());
  const int z = std::abs(a.z() - b.z());
  // The three distances in ascending order (lo <= mid <= hi).
  const int lo = std::min({x, y, z});
  const int hi = std::max({x, y, z});
  const int mid = x + y + z - lo - hi;
  return (kSqrt3 - kSqrt2) * lo + (kSqrt2 - 1.0) * mid + hi;
}

std::size_t hashAddress(VoxelAddress key) {
  std::uint64_t x = static_cast<std::uint64_t>(key);
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return static_cast<std::size_t>(x);
}

/// The 26 moves of a voxel, in the order dx, dy, dz = -1..1 (dz fastest). Cell c of the 3x3x3
/// neighbourhood has offset ((c / 9) - 1, (c / 3) % 3 - 1, c % 3 - 1); cell 13 is the voxel itself.
struct NeighbourMove {
  int cell;                      ///< neighbourhood cell of the target voxel
  double cost;                   ///< step length in voxels: 1, sqrt 2 or sqrt 3
  std::uint32_t required_cells;  ///< bits of the cells that must be traversable (target included)
};
struct NeighbourMoves {
  Index3 offset[27];
  std::vector<NeighbourMove> moves;
};

const NeighbourMoves& neighbourMoves() {
  static const NeighbourMoves table = [] {
    NeighbourMoves t;
    auto cellOf = [](int dx, int dy, int dz) { return (dx + 1) * 9 + (dy + 1) * 3 + (dz + 1); };
    static constexpr double kStep[4] = {0.0, 1.0, kSqrt2, kSqrt3};
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          t.offset[cellOf(dx, dy, dz)] = Index3(dx, dy, dz);
          const int moved = (dx != 0) + (dy != 0) + (dz != 0);
          if (moved == 0) continue;
          // Every cell of the cube spanned by the move except the start voxel.
          std::uint32_t required = 0;
          for (int ex = 0; ex <= (dx != 0); ++ex)
            for (int ey = 0; ey <= (dy != 0); ++ey)
              for (int ez = 0; ez <= (dz != 0); ++ez)
                if (ex + ey + ez > 0) required |= 1u << cellOf(ex * dx, ey * dy, ez * dz);
          t.moves.push_back({cellOf(dx, dy, dz), kStep[moved], required});
        }
      }
    }
    return t;
  }();
  return table;
}

bool heapLess(const auto& a, const auto& b) {
  // Min-heap on f; ties broken by node index (deterministic).
  return a.f > b.f || (a.f == b.f && a.node > b.node);
}

}  // namespace

std::string_view toString(UnknownPolicy policy) {
  switch (policy) {
    case UnknownPolicy::kBlocked:
      return "blocked";
    case UnknownPolicy::kOptimistic:
      return "optimistic";
    case UnknownPolicy::kClear:
      return "clear";
  }
  return "invalid";
}

std::string_view toString(PathStatus status) {
  switch (status) {
    case PathStatus::kSuccess:
      return "success";
    case PathStatus::kNoPath:
      return "no_path";
    case PathStatus::kBudgetExhausted:
      return "budget_exhausted";
    case PathStatus::kStartBlocked:
      return "start_blocked";
    case PathStatus::kGoalBlocked:
      return "goal_blocked";
    case PathStatus::kOutsideMap:
      return "outside_map";
  }
  return "unknown";
}

void AStarConfig::validate() const {
  checkField(std::isfinite(heuristic_weight) && heuristic_weight >= 1.0, "AStarConfig",
             "heuristic_weight", heuristic_weight, "must be finite and >= 1");
  checkField(max_expansions >= 1, "AStarConfig", "max_expansions", max_expansions, "must be >= 1");
  checkField(goal_pocket_expansions >= 0, "AStarConfig", "goal_pocket_expansions",
             goal_pocket_expansions, "must be >= 0 (0 = off)");
  checkField(lattice_step >= 1 && lattice_step <= 8, "AStarConfig", "lattice_step", lattice_step,
             "must be in [1, 8] voxels");
}

namespace {

/// True when every voxel within `reach` (a cube) of `i` lies inside the map's border-clear box
/// and, when `confine`, the exploration box: its voxels can then be read by address.
bool cubeInside(const map::OccupancyGrid& grid, const Index3& i, int reach, bool confine) {
  const Index3 r = Index3::Constant(reach);
  return grid.clearOfMapBorder(i - r) && grid.clearOfMapBorder(i + r) &&
         (!confine || (grid.inExplorationBox(i - r) && grid.inExplorationBox(i + r)));
}

/// isTraversable() of a voxel known to lie inside the map's border-clear box and (when confined)
/// the exploration box.
bool isTraversableInside(const map::OccupancyGrid& grid, VoxelAddress a, UnknownPolicy unknown) {
  if (grid.isInflatedOccupiedAt(a)) return false;
  const map::VoxelState s = grid.stateAt(a);
  if (s == map::VoxelState::kOccupied) return false;
  if (unknown == UnknownPolicy::kClear && grid.isNearUnknownAt(a)) return false;
  return s == map::VoxelState::kFree || unknown == UnknownPolicy::kOptimistic;
}

}  // namespace

bool isTraversable(const map::OccupancyGrid& grid, const Index3& i, UnknownPolicy unknown,
                   bool confine_to_exploration_box) {
  if (!grid.clearOfMapBorder(i)) return false;
  if (confine_to_exploration_box && !grid.inExplorationBox(i)) return false;
  return isTraversableInside(grid, grid.geometry().indexToAddress(i), unknown);
}

bool isSegmentTraversable(const map::OccupancyGrid& grid, const Vec3& from_W, const Vec3& to_W,
                          UnknownPolicy unknown, bool confine_to_exploration_box) {
  if (!from_W.allFinite() || !to_W.allFinite()) return false;
  return map::forEachVoxelOnSegment(
      (from_W - grid.geometry().origin()) / grid.geometry().resolution(),
      (to_W - grid.geometry().origin()) / grid.geometry().resolution(),
      [&](const Index3& i) { return isTraversable(grid, i, unknown, confine_to_exploration_box); });
}

GridAStar::GridAStar(const AStarConfig& config) : config_(config) {
  config_.validate();
  rehash(1024);
}

void GridAStar::rehash(std::size_t capacity) {
  std::vector<Slot> old = std::move(table_);
  const std::uint32_t old_generation = generation_;
  table_.assign(capacity, Slot{0, -1, 0});
  ++generation_;
  if (generation_ == 0) generation_ = 1;
  for (const Slot& s : old) {
    if (s.generation != old_generation || s.node < 0) continue;
    std::size_t h = hashAddress(s.key) & (capacity - 1);
    while (table_[h].generation == generation_) h = (h + 1) & (capacity - 1);
    table_[h] = Slot{s.key, s.node, generation_};
  }
}

std::int32_t GridAStar::findOrInsert(VoxelAddress key, const Index3& index, bool& inserted) {
  if (2 * (nodes_.size() + 1) > table_.size()) rehash(table_.size() * 2);
  const std::size_t mask = table_.size() - 1;
  std::size_t h = hashAddress(key) & mask;
  while (table_[h].generation == generation_) {
    if (table_[h].key == key) {
      inserted = false;
      return table_[h].node;
    }
    h = (h + 1) & mask;
  }
  const auto node = static_cast<std::int32_t>(nodes_.size());
  table_[h] = Slot{key, node, generation_};
  nodes_.push_back(Node{key, index, 0.0, -1, false});
  inserted = true;
  return node;
}

PathResult GridAStar::search(const map::OccupancyGrid& grid, const Vec3& start_W,
                             const Vec3& goal_W) {
  return search(grid, start_W, goal_W, config_.unknown);
}

PathResult GridAStar::search(const map::OccupancyGrid& grid, const Vec3& start_W,
                             const Vec3& goal_W, UnknownPolicy unknown) {
  PathResult result = searchUncounted(grid, start_W, goal_W, unknown);
  total_expansions_ += result.expansions;
  return result;
}

PathResult GridAStar::searchUncounted(const map::OccupancyGrid& grid, const Vec3& start_W,
                                      const Vec3& goal_W, UnknownPolicy unknown) {
  PathResult result;
  const GridGeometry& geom = grid.geometry();
  const bool confine = config_.confine_to_exploration_box;
  auto inside = [&](const Vec3& p) {
    if (!geom.contains(p)) return false;
    return !confine || grid.inExplorationBox(geom.positionToIndex(p));
  };
  if (!inside(start_W) || !inside(goal_W)) {
    result.status = PathStatus::kOutsideMap;
    return result;
  }
  const Index3 start = geom.positionToIndex(start_W);
  const Index3 goal = geom.positionToIndex(goal_W);
  if (!isTraversable(grid, start, unknown, confine)) {
    result.status = PathStatus::kStartBlocked;
    return result;
  }
  if (!isTraversable(grid, goal, unknown, confine)) {
    result.status = PathStatus::kGoalBlocked;
    return result;
  }
  if (start == goal || (config_.straight_line_shortcut &&
                        isSegmentTraversable(grid, start_W, goal_W, unknown, confine))) {
    result.status = PathStatus::kSuccess;
    result.path_W = {start_W, goal_W};
    result.length_m = (goal_W - start_W).norm();
    result.straight_line = start != goal;
    result.lattice_cost_m = octile(start, goal) * geom.resolution();
    return result;
  }

  if (config_.goal_pocket_expansions > 0) {
    // Search backwards from the goal with a small budget: a goal inside a small closed pocket is
    // proven unreachable without flooding the (large) component of the start; a goal close to
    // the start is answered directly (moves are symmetric, so the reversed path is valid). The
    // coarse lattice gets the budget of the same volume (step^3 fewer nodes).
    const std::int64_t step3 =
        std::int64_t{config_.lattice_step} * config_.lattice_step * config_.lattice_step;
    PathResult back =
        searchConfiguredLattice(grid, goal_W, start_W, unknown, config_.goal_pocket_expansions,
                                std::max<std::int64_t>(1, config_.goal_pocket_expansions / step3));
    if (back.status != PathStatus::kBudgetExhausted) {
      std::reverse(back.path_W.begin(), back.path_W.end());
      return back;
    }
    PathResult forward = searchConfiguredLattice(grid, start_W, goal_W, unknown,
                                                 config_.max_expansions, config_.max_expansions);
    forward.expansions += back.expansions;
    return forward;
  }
  return searchConfiguredLattice(grid, start_W, goal_W, unknown, config_.max_expansions,
                                 config_.max_expansions);
}

PathResult GridAStar::searchConfiguredLattice(const map::OccupancyGrid& grid, const Vec3& start_W,
                                              const Vec3& goal_W, UnknownPolicy unknown,
                                              std::int64_t max_expansions,
                                              std::int64_t coarse_max_expansions) {
  if (config_.lattice_step == 1) {
    return searchLattice(grid, start_W, goal_W, unknown, max_expansions);
  }
  PathResult coarse = searchCoarseLattice(grid, start_W, goal_W, unknown, coarse_max_expansions);
  if (coarse.status != PathStatus::kNoPath) return coarse;
  // The coarse lattice may miss a gap narrower than its spacing: the map's lattice decides.
  PathResult fine = searchLattice(grid, start_W, goal_W, unknown, max_expansions);
  fine.expansions += coarse.expansions;
  return fine;
}

void GridAStar::beginBatch() {
  batch_ = true;
  clearSteps();
}

void GridAStar::endBatch() {
  batch_ = false;
  clearSteps();
}

void GridAStar::clearSteps() {
  batch_grid_ = nullptr;
  num_steps_ = 0;
  ++steps_generation_;
  if (steps_generation_ == 0) {
    steps_.assign(steps_.size(), StepSlot{0, 0, 0});
    steps_generation_ = 1;
  }
}

void GridAStar::useBatchGrid(const map::OccupancyGrid& grid) {
  if (batch_grid_ != &grid) {
    clearSteps();
    batch_grid_ = &grid;
  }
}

bool GridAStar::findSteps(std::uint64_t key, std::uint32_t& mask) const {
  if (steps_.empty()) return false;
  const std::size_t size_mask = steps_.size() - 1;
  for (std::size_t h = hashAddress(static_cast<VoxelAddress>(key)) & size_mask;
       steps_[h].generation == steps_generation_; h = (h + 1) & size_mask) {
    if (steps_[h].key == key) {
      mask = steps_[h].mask;
      return true;
    }
  }
  return false;
}

void GridAStar::rememberSteps(std::uint64_t key, std::uint32_t mask) {
  if (2 * (num_steps_ + 1) > steps_.size()) {
    // Grow: re-insert the current generation's entries into a table twice the size.
    std::vector<StepSlot> old = std::move(steps_);
    steps_.assign(std::max<std::size_t>(1024, 2 * old.size()), StepSlot{0, 0, 0});
    const std::uint32_t old_generation = steps_generation_;
    steps_generation_ = 1;
    const std::size_t size_mask = steps_.size() - 1;
    for (const StepSlot& e : old) {
      if (e.generation != old_generation) continue;
      std::size_t h = hashAddress(static_cast<VoxelAddress>(e.key)) & size_mask;
      while (steps_[h].generation == steps_generation_) h = (h + 1) & size_mask;
      steps_[h] = StepSlot{e.key, e.mask, steps_generation_};
    }
  }
  const std::size_t size_mask = steps_.size() - 1;
  std::size_t h = hashAddress(static_cast<VoxelAddress>(key)) & size_mask;
  while (steps_[h].generation == steps_generation_) h = (h + 1) & size_mask;
  steps_[h] = StepSlot{key, mask, steps_generation_};
  ++num_steps_;
}

void GridAStar::resetSearch() {
  // Invalidate the table by bumping the generation.
  nodes_.clear();
  open_.clear();
  ++generation_;
  if (generation_ == 0) {
    table_.assign(table_.size(), Slot{0, -1, 0});
    generation_ = 1;
  }
}

PathResult GridAStar::tracePath(const GridGeometry& geom, std::int32_t reached, const Vec3& start_W,
                                const Vec3& goal_W) const {
  // Polyline: start_W, the centres of the nodes after the start node up to `reached` (the goal
  // voxel's own centre left out), goal_W.
  const auto node = [&](std::int32_t k) -> const Node& {
    return nodes_[static_cast<std::size_t>(k)];
  };
  const auto centre = [&](std::int32_t k) { return geom.indexToPosition(node(k).index); };
  const Index3 goal = geom.positionToIndex(goal_W);
  PathResult result;
  result.status = PathStatus::kSuccess;
  result.lattice_cost_m = node(reached).g * geom.resolution();
  std::int32_t k = reached;
  if (node(reached).index == goal) {
    k = node(reached).parent;
  } else {
    result.lattice_cost_m += (geom.indexToPosition(goal) - centre(reached)).norm();
  }
  std::vector<Vec3> reversed{goal_W};
  for (; k >= 0 && node(k).parent >= 0; k = node(k).parent) reversed.push_back(centre(k));
  reversed.push_back(start_W);
  result.path_W.assign(reversed.rbegin(), reversed.rend());
  for (std::size_t j = 1; j < result.path_W.size(); ++j) {
    result.length_m += (result.path_W[j] - result.path_W[j - 1]).norm();
  }
  return result;
}

template <class ReachesGoal, class Expand>
PathResult GridAStar::searchWith(const GridGeometry& geom, const Vec3& start_W, const Vec3& goal_W,
                                 std::int64_t max_expansions, const ReachesGoal& reaches_goal,
                                 const Expand& expand) {
  PathResult result;
  const Index3 start = geom.positionToIndex(start_W);
  const Index3 goal = geom.positionToIndex(goal_W);
  resetSearch();
  const double w = config_.heuristic_weight;
  bool inserted = false;
  const std::int32_t s = findOrInsert(geom.indexToAddress(start), start, inserted);
  nodes_[static_cast<std::size_t>(s)].g = 0.0;
  open_.push_back(Open{w * octile(start, goal), s});
  std::int32_t reached = -1;
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(),
                  [](const Open& a, const Open& b) { return heapLess(a, b); });
    const Open top = open_.back();
    open_.pop_back();
    Node& n = nodes_[static_cast<std::size_t>(top.node)];
    if (n.closed) continue;
    n.closed = true;
    if (reaches_goal(n.address, n.index)) {
      reached = top.node;
      break;
    }
    if (result.expansions >= max_expansions) {
      result.status = PathStatus::kBudgetExhausted;
      return result;
    }
    ++result.expansions;
    const double g = n.g;
    const VoxelAddress here = n.address;
    const Index3 here_index = n.index;
    // Relaxes the edge to voxel j of length `cost` (in voxels).
    const auto relax = [&](const Index3& j, double cost) {
      const double g2 = g + cost;
      const std::int32_t m = findOrInsert(geom.indexToAddress(j), j, inserted);
      Node& nm = nodes_[static_cast<std::size_t>(m)];  // nodes_ may have grown: re-fetch
      if (!inserted && (nm.closed || nm.g <= g2)) return;
      nm.g = g2;
      nm.parent = top.node;
      open_.push_back(Open{g2 + w * octile(j, goal), m});
      std::push_heap(open_.begin(), open_.end(),
                     [](const Open& a, const Open& b) { return heapLess(a, b); });
    };
    expand(here, here_index, relax);
  }
  if (reached < 0) {
    result.status = PathStatus::kNoPath;
    return result;
  }
  PathResult path = tracePath(geom, reached, start_W, goal_W);
  path.expansions = result.expansions;
  return path;
}

PathResult GridAStar::searchLattice(const map::OccupancyGrid& grid, const Vec3& start_W,
                                    const Vec3& goal_W, UnknownPolicy unknown,
                                    std::int64_t max_expansions) {
  const GridGeometry& geom = grid.geometry();
  const bool confine = config_.confine_to_exploration_box;
  const VoxelAddress goal_address = geom.indexToAddress(geom.positionToIndex(goal_W));
  const NeighbourMoves& moves = neighbourMoves();
  const auto reaches_goal = [&](VoxelAddress a, const Index3&) { return a == goal_address; };
  // Address offsets of the 27 cells (addresses are linear in the index).
  std::array<VoxelAddress, 27> cell_stride{};
  for (int c = 0; c < 27; ++c)
    cell_stride[static_cast<std::size_t>(c)] = geom.indexToAddress(moves.offset[c]);
  if (batch_) useBatchGrid(grid);
  // Traversability of the 3x3x3 neighbourhood, one bit per cell. When the neighbourhood lies
  // inside the boxes, only the voxels themselves are read.
  const auto traversable_cells = [&](VoxelAddress here, const Index3& i) {
    std::uint32_t free_cells = 0;
    if (cubeInside(grid, i, 1, confine)) {
      for (int c = 0; c < 27; ++c) {
        if (c != 13 &&
            isTraversableInside(grid, here + cell_stride[static_cast<std::size_t>(c)], unknown)) {
          free_cells |= 1u << c;
        }
      }
    } else {
      for (int c = 0; c < 27; ++c) {
        if (c != 13 && isTraversable(grid, i + moves.offset[c], unknown, confine)) {
          free_cells |= 1u << c;
        }
      }
    }
    return free_cells;
  };
  const auto expand = [&](VoxelAddress here, const Index3& i, const auto& relax) {
    // Read once per expansion (and once per batch).
    const std::uint32_t free_cells =
        stepsOf(stepKey(here, unknown, false), [&] { return traversable_cells(here, i); });
    for (const NeighbourMove& move : moves.moves) {
      // No corner cutting: a diagonal move needs every cell of the cube it spans, so the straight
      // segment between the two voxel centres stays in traversable voxels.
      if ((move.required_cells & ~free_cells) != 0) continue;
      relax(i + moves.offset[move.cell], move.cost);
    }
  };
  return searchWith(geom, start_W, goal_W, max_expansions, reaches_goal, expand);
}

PathResult GridAStar::searchCoarseLattice(const map::OccupancyGrid& grid, const Vec3& start_W,
                                          const Vec3& goal_W, UnknownPolicy unknown,
                                          std::int64_t max_expansions) {
  const GridGeometry& geom = grid.geometry();
  const bool confine = config_.confine_to_exploration_box;
  const Index3 goal = geom.positionToIndex(goal_W);
  const int step = config_.lattice_step;
  const NeighbourMoves& moves = neighbourMoves();
  if (batch_) useBatchGrid(grid);
  const auto reaches_goal = [&](VoxelAddress, const Index3& i) {
    if (i == goal) return true;
    if ((i - goal).cwiseAbs().maxCoeff() >= step) return false;
    return isSegmentTraversable(grid, geom.indexToPosition(i), goal_W, unknown, confine);
  };
  // Bit m of a node's mask: step m (moves.moves order) is admissible.
  const auto admissible_steps = [&](VoxelAddress here, const Index3& i) {
    // When the whole neighbourhood lies inside the boxes, only the voxels themselves are read.
    const bool inside = cubeInside(grid, i, step, confine);
    std::uint32_t mask = 0;
    for (std::size_t m = 0; m < moves.moves.size(); ++m) {
      // A step of `step` voxels is admissible when every voxel it passes is traversable (the
      // voxels on its diagonal; corners may be cut, as FUEL's tour-cost search samples a step).
      const Index3& d = moves.offset[moves.moves[m].cell];
      bool free = true;
      if (inside) {
        const VoxelAddress stride = geom.indexToAddress(d);  // addresses are linear in the index
        for (int k = 1; k <= step && free; ++k)
          free = isTraversableInside(grid, here + k * stride, unknown);
      } else {
        for (int k = 1; k <= step && free; ++k)
          free = isTraversable(grid, i + k * d, unknown, confine);
      }
      if (free) mask |= std::uint32_t{1} << m;
    }
    return mask;
  };
  const auto expand = [&](VoxelAddress here, const Index3& i, const auto& relax) {
    const std::uint32_t mask =
        stepsOf(stepKey(here, unknown, true), [&] { return admissible_steps(here, i); });
    for (std::size_t m = 0; m < moves.moves.size(); ++m) {
      if ((mask >> m & 1u) == 0) continue;
      const NeighbourMove& move = moves.moves[m];
      relax(i + step * moves.offset[move.cell], step * move.cost);
    }
  };
  return searchWith(geom, start_W, goal_W, max_expansions, reaches_goal, expand);
}

}  // namespace stem::motion
