// The cave-gen family (scene_generators.h, docs/scenes.md).

#include "stem/sim/generator_parts.h"
#include "stem/sim/scene_generators.h"

namespace stem::sim {

using namespace detail;

namespace {

/// The tunnel lattice of a cave-gen family: nodes i in [0, nx) at x = 7.5 i and j in
/// [j_min, j_max] at y = 7.5 j; the start node is (0, 0).
struct CaveLattice {
  const char* family;
  int nx;
  int j_min, j_max;
};

// cave-gen: branching tunnels on a 7.5 m lattice with height changes.
Scene makeCaveOnLattice(std::uint64_t seed, const CaveLattice& lattice) {
  const double pitch = 7.5;
  const int nx = lattice.nx, ny = lattice.j_max - lattice.j_min + 1;
  const int j_min = lattice.j_min, j_max = lattice.j_max;
  const int nodes = nx * ny;
  for (int attempt = 0; attempt < 50; ++attempt) {
    Random rng = Random(seed).split(static_cast<std::uint64_t>(attempt));
    Scene scene;
    scene.name = std::string(lattice.family) + ":" + std::to_string(seed);
    scene.description = "procedural cave (branching tunnels 2.6-3.2 m wide with height changes)";
    if (nodes != 12) {
      scene.description += ", " + std::to_string(nx) + " x " + std::to_string(ny) + " lattice";
    }
    // The lattice plus a 3.5 m margin in x and 5.5 m in y (room for the chambers and the noise).
    const Vec2 lo(-4.0, pitch * j_min - 5.5), hi(pitch * (nx - 1) + 3.5, pitch * j_max + 5.5);
    scene.map_bounds = {Vec3(lo.x(), lo.y(), -0.2), Vec3(hi.x(), hi.y(), 3.4)};
    scene.exploration_box = {Vec3(lo.x(), lo.y(), 0), Vec3(hi.x(), hi.y(), 2.6)};
    scene.target_label = "human";
    auto nodeId = [&](int i, int j) { return i * ny + (j - j_min); };
    std::vector<double> floor(nodes, 0.0);
    std::vector<std::vector<int>> adj(nodes);
    // Random spanning tree from the start node (0, 0) by randomized Prim, then 1-2 extra loops.
    std::vector<char> in_tree(nodes, 0);
    std::vector<std::pair<int, int>> edges, frontier;
    auto neighbours = [&](int n) {
      std::vector<int> out;
      const int i = n / ny, j = n % ny + j_min;
      if (i > 0) out.push_back(nodeId(i - 1, j));
      if (i + 1 < nx) out.push_back(nodeId(i + 1, j));
      if (j > j_min) out.push_back(nodeId(i, j - 1));
      if (j < j_max) out.push_back(nodeId(i, j + 1));
      return out;
    };
    const int start_node = nodeId(0, 0);
    in_tree[start_node] = 1;
    for (int m : neighbours(start_node)) frontier.emplace_back(start_node, m);
    // Two thirds of the lattice or more (8 to 12 of cave-gen's 12 nodes).
    const int target_tree_size = static_cast<int>(rng.uniformInt((2 * nodes + 2) / 3, nodes));
    int tree_size = 1;
    while (!frontier.empty() && tree_size < target_tree_size) {
      const auto k = static_cast<std::size_t>(
          rng.uniformInt(0, static_cast<std::int64_t>(frontier.size()) - 1));
      const auto [a, b] = frontier[k];
      frontier.erase(frontier.begin() + static_cast<std::ptrdiff_t>(k));
      if (in_tree[b]) continue;
      in_tree[b] = 1;
      ++tree_size;
      edges.emplace_back(a, b);
      // Height change along the edge: floor steps of -0.3 .. +0.3 m, kept in [0, 0.6].
      floor[b] = std::clamp(floor[a] + rng.uniform(-0.3, 0.3), 0.0, 0.6);
      for (int m : neighbours(b))
        if (!in_tree[m]) frontier.emplace_back(b, m);
    }
    const int loops = static_cast<int>(rng.uniformInt(0, nodes / 6));
    for (int l = 0; l < loops; ++l) {
      const int a = static_cast<int>(rng.uniformInt(0, nodes - 1));
      if (!in_tree[a]) continue;
      for (int b : neighbours(a)) {
        if (!in_tree[b]) continue;
        if (std::find(edges.begin(), edges.end(), std::make_pair(a, b)) != edges.end() ||
            std::find(edges.begin(), edges.end(), std::make_pair(b, a)) != edges.end())
          continue;
        edges.emplace_back(a, b);
        break;
      }
    }
    for (const auto& [a, b] : edges) {
      adj[a].push_back(b);
      adj[b].push_back(a);
    }
    auto pos = [&](int n) { return Vec2(pitch * (n / ny), pitch * (n % ny + j_min)); };
    TunnelCarver carver({scene.map_bounds.min, scene.map_bounds.max}, 0.2, rng.engine()(), 0.25);
    std::vector<double> half_width(edges.size());
    for (std::size_t e = 0; e < edges.size(); ++e) {
      half_width[e] = rng.uniform(1.3, 1.6);
      const auto [a, b] = edges[e];
      carver.add(
          TunnelSegment{pos(a), pos(b), floor[a], floor[b], half_width[e], rng.uniform(2.3, 2.7)});
    }
    for (int n = 0; n < nodes; ++n) {
      if (!in_tree[n]) continue;
      const double r = adj[n].size() >= 3 ? rng.uniform(2.2, 2.8) : 1.6;
      carver.add(Chamber{pos(n), r, floor[n], 2.6});
    }
    const ObjectId rock =
        scene.addObject({"cave_rock", scene.labelValue("wall"), SegmentationMode::kMarker});
    scene.addMesh(rock, carver.surface());
    scene.start = Pose{Vec3(0, 0, floor[start_node] + 1.0), 0.0};
    // Target: at the tree node farthest (in hops) from the start, offset up to 0.8 m from its
    // centre.
    std::vector<int> hops(nodes, -1);
    std::deque<int> queue{start_node};
    hops[start_node] = 0;
    while (!queue.empty()) {
      const int n = queue.front();
      queue.pop_front();
      for (int m : adj[n])
        if (hops[m] < 0) {
          hops[m] = hops[n] + 1;
          queue.push_back(m);
        }
    }
    const int far_node =
        static_cast<int>(std::max_element(hops.begin(), hops.end()) - hops.begin());
    if (hops[far_node] < 2) continue;
    const Vec2 target_xy = pos(far_node) + Vec2(rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8));
    const auto target_floor = carver.floorHeight(target_xy, floor[far_node]);
    if (!target_floor || !carver.isFree(Vec3(target_xy.x(), target_xy.y(), *target_floor + 0.5)))
      continue;
    addProp(scene, "human", "human", target_xy, *target_floor, rng.uniform(-kPi, kPi), true);
    // Clues: candidate floor points on random tunnel axes with a lateral offset; the floor height
    // is the tunnel's floor there, and the prop's full height must be free space.
    auto candidate = [&](Random& r) -> std::optional<Vec3> {
      const auto e =
          static_cast<std::size_t>(r.uniformInt(0, static_cast<std::int64_t>(edges.size()) - 1));
      const auto [a, b] = edges[e];
      const double t = r.uniform(0, 1);
      const Vec2 axis = pos(b) - pos(a);
      const Vec2 normal = Vec2(-axis.y(), axis.x()).normalized();
      const Vec2 xy = pos(a) + t * axis + r.uniform(-0.5, 0.5) * half_width[e] * normal;
      const double z = floor[a] + t * (floor[b] - floor[a]);
      const auto ground = carver.floorHeight(xy, z);
      if (!ground) return std::nullopt;
      for (double h = 0.1; h < 1.0; h += 0.2) {
        if (!carver.isFree(Vec3(xy.x(), xy.y(), *ground + h))) return std::nullopt;
      }
      return Vec3(xy.x(), xy.y(), *ground);
    };
    try {
      placeClues(scene, rng, target_xy, defaultClueRules(), candidate);
    } catch (const Error&) {
      continue;
    }
    if (isTargetVisibleFrom(scene, scene.start.position_W)) continue;
    if (!isReachable(scene, scene.start.position_W,
                     Vec3(target_xy.x(), target_xy.y(), floor[far_node] + 1.0), 0.3, 0.3)) {
      continue;
    }
    return scene;
  }
  fail(lattice.family, ": seed ", seed, ": no valid layout in 50 attempts");
}

}  // namespace

Scene makeCaveGen(std::uint64_t seed) { return makeCaveOnLattice(seed, {"cave-gen", 4, -1, 1}); }

Scene makeCaveGenLarge(std::uint64_t seed) {
  return makeCaveOnLattice(seed, {"cave-gen-large", 12, -3, 4});
}

}  // namespace stem::sim
