#include "stem/sim/scene_analysis.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <queue>

#include "stem/core/error.h"
#include "stem/core/scaled_camera.h"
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

std::optional<OracleView> oracleTargetView(const Scene& scene, const Vec3& start_W,
                                           const OracleConfig& config) {
  constexpr const char* kOwner = "OracleConfig";
  checkField(std::isfinite(config.radius_m) && config.radius_m >= 0, kOwner, "radius_m",
             config.radius_m, "must be finite and >= 0 m");
  checkField(std::isfinite(config.cell_m) && config.cell_m > 0, kOwner, "cell_m", config.cell_m,
             "must be finite and > 0 m");
  checkField(std::isfinite(config.max_view_distance_m) && config.max_view_distance_m > 0, kOwner,
             "max_view_distance_m", config.max_view_distance_m, "must be finite and > 0 m");
  checkField(config.min_fraction > 0 && config.min_fraction <= 1, kOwner, "min_fraction",
             config.min_fraction, "must be in (0, 1]");
  checkField(config.camera_offset_B.allFinite(), kOwner, "camera_offset_B",
             config.camera_offset_B.transpose(), "must be finite");
  checkField(config.render_stride >= 1, kOwner, "render_stride", config.render_stride,
             "must be >= 1");
  config.camera.validate();
  if (scene.targets.empty() || !start_W.allFinite()) return std::nullopt;

  // Target samples (triangle centroids) and centres.
  std::vector<std::vector<Vec3>> samples(scene.objects().size());
  for (std::size_t i = 0; i < scene.numTriangles(); ++i) {
    samples[scene.tags()[i].object].push_back(
        (scene.corner(i, 0) + scene.corner(i, 1) + scene.corner(i, 2)) / 3.0);
  }
  std::vector<std::pair<ObjectId, Vec3>> centres;
  for (const ObjectId target : scene.targets) {
    if (samples[target].empty()) continue;
    Vec3 c = Vec3::Zero();
    for (const Vec3& q : samples[target]) c += q;
    centres.emplace_back(target, c / static_cast<double>(samples[target].size()));
  }
  const auto nearTarget = [&](const Vec3& p) {
    for (const auto& [target, centre] : centres) {
      for (const Vec3& q : samples[target]) {
        if ((q - p).norm() <= config.max_view_distance_m) return true;
      }
    }
    return false;
  };

  const GridGeometry grid(scene.exploration_box, config.cell_m);
  const CollisionChecker checker(scene);
  const Renderer renderer(scene);
  const CameraIntrinsics camera = scaledCamera(config.camera, config.render_stride);
  const Transform mount = cameraMount(config.camera_offset_B);
  std::vector<std::int8_t> free(static_cast<std::size_t>(grid.numVoxels()), -1);  // -1 untested
  const auto isFree = [&](const Index3& i) {
    auto& f = free[static_cast<std::size_t>(grid.indexToAddress(i))];
    if (f < 0) f = checker.sphereCollides(grid.indexToPosition(i), config.radius_m) ? 0 : 1;
    return f == 1;
  };
  const Index3 start = grid.positionToIndex(start_W);
  if (!grid.contains(start) || !isFree(start)) return std::nullopt;

  // Dijkstra in path length; every finalised cell near a target is tried once.
  std::vector<double> distance(free.size(), std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, VoxelAddress>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  distance[static_cast<std::size_t>(grid.indexToAddress(start))] = 0.0;
  queue.emplace(0.0, grid.indexToAddress(start));
  OracleView result;
  RenderedFrame frame;
  while (!queue.empty()) {
    const auto [d, address] = queue.top();
    queue.pop();
    if (d > distance[static_cast<std::size_t>(address)]) continue;
    const Index3 i = grid.addressToIndex(address);
    const Vec3 p = grid.indexToPosition(i);
    if (nearTarget(p)) {
      for (const auto& [target, centre] : centres) {
        const Vec3 to = centre - p;
        const Pose body{p, std::atan2(to.y(), to.x())};
        const Transform T_W_C = body.toTransform() * mount;
        const auto hit = checker.segmentHit(T_W_C.translation(), centre);
        if (hit && hit->object != target) continue;
        renderer.render(camera, T_W_C, frame);
        ++result.renders;
        const double fraction = pixelFraction(frame.labels, scene.targetValue());
        if (fraction >= config.min_fraction) {
          result.path_length_m = d;
          result.view = body;
          result.fraction = fraction;
          return result;
        }
      }
    }
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Index3 n = i + Index3(dx, dy, dz);
          if (!grid.contains(n) || !isFree(n)) continue;
          const double nd = d + config.cell_m * std::sqrt(double(dx * dx + dy * dy + dz * dz));
          double& best = distance[static_cast<std::size_t>(grid.indexToAddress(n))];
          if (nd < best) {
            best = nd;
            queue.emplace(nd, grid.indexToAddress(n));
          }
        }
      }
    }
  }
  return std::nullopt;
}

}  // namespace stem::sim
