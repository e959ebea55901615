#include "stem/sim/scene_analysis.h"

#include <deque>

#include "stem/core/error.h"
#include "stem/sim/renderer.h"

namespace stem::sim {

bool isTargetVisibleFrom(const Scene& scene, const Vec3& p_W) {
  if (scene.targets.empty()) return false;
  std::vector<std::vector<Vec3>> samples(scene.objects().size());
  for (std::size_t i = 0; i < scene.numTriangles(); ++i) {
    const ObjectId o = scene.tags()[i].object;
    samples[o].push_back((scene.corner(i, 0) + scene.corner(i, 1) + scene.corner(i, 2)) / 3.0);
  }
  const Renderer renderer(scene);
  for (ObjectId target : scene.targets) {
    for (const Vec3& q : samples[target]) {
      const Vec3 d = q - p_W;
      const double dist = d.norm();
      if (dist < 1e-9) return true;
      const RayHit hit = renderer.castRay(p_W, d, dist + 1e-3);
      if (!hit.hit() || hit.object == target || hit.distance_m >= dist - 1e-4) return true;
    }
  }
  return false;
}

bool isReachable(const Scene& scene, const Vec3& from_W, const Vec3& to_W, double radius_m,
                 double cell_m) {
  if (!(cell_m > 0) || !(radius_m >= 0)) fail("isReachable: cell_m must be > 0 and radius_m >= 0");
  const GridGeometry grid(scene.exploration_box, cell_m);
  const CollisionChecker checker(scene);
  std::vector<std::int8_t> state(static_cast<std::size_t>(grid.numVoxels()),
                                 -1);  // -1 unknown, 0 blocked, 1 free
  auto isFree = [&](const Index3& i) {
    auto& s = state[static_cast<std::size_t>(grid.indexToAddress(i))];
    if (s < 0) s = checker.sphereCollides(grid.indexToPosition(i), radius_m) ? 0 : 1;
    return s == 1;
  };
  const Index3 start = grid.positionToIndex(from_W), goal = grid.positionToIndex(to_W);
  if (!grid.contains(start) || !isFree(start)) return false;
  std::vector<char> seen(state.size(), 0);
  std::deque<Index3> queue{start};
  seen[static_cast<std::size_t>(grid.indexToAddress(start))] = 1;
  const Index3 steps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  while (!queue.empty()) {
    const Index3 i = queue.front();
    queue.pop_front();
    if ((i - goal).cwiseAbs().maxCoeff() <= 1) return true;
    for (const Index3& s : steps) {
      const Index3 n = i + s;
      if (!grid.contains(n)) continue;
      auto& flag = seen[static_cast<std::size_t>(grid.indexToAddress(n))];
      if (flag || !isFree(n)) continue;
      flag = 1;
      queue.push_back(n);
    }
  }
  return false;
}

}  // namespace stem::sim
