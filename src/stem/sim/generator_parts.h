#pragma once
// Parts shared by the scene generators (scene_generators.h; cave_scene.cpp, earthquake_gen.cpp,
// cave_gen.cpp): yaw placement, the tunnel carver with its value noise, labelled props and the
// clue placement rules. Internal to the sim module.

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>

#include "stem/core/error.h"
#include "stem/core/paths.h"
#include "stem/core/random.h"
#include "stem/sim/renderer.h"
#include "stem/sim/scene_analysis.h"
#include "stem/sim/scene_generators.h"
#include "stem/sim/scene_loader.h"

namespace stem::sim::detail {

inline Transform placeYaw(const Vec3& p, double yaw = 0.0) {
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

// ---------------------------------------------------------------------------------------------
// Tunnel carving: free space = union of arched tunnel segments, round chambers and clearance
// spheres on a voxel grid; the rock surface is the set of faces between free and solid voxels.

/// Smooth value noise in [-1, 1] on a 1 m lattice (bilinear with smoothstep), seeded.
class ValueNoise {
 public:
  explicit ValueNoise(std::uint64_t seed) : seed_(seed) {}
  double operator()(double x, double y) const {
    const double fx = std::floor(x), fy = std::floor(y);
    const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
    auto s = [](double t) { return t * t * (3 - 2 * t); };
    const double tx = s(x - fx), ty = s(y - fy);
    const double a = lattice(ix, iy), b = lattice(ix + 1, iy), c = lattice(ix, iy + 1),
                 d = lattice(ix + 1, iy + 1);
    return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
  }

 private:
  double lattice(std::int64_t x, std::int64_t y) const {
    std::uint64_t h = seed_ ^ (static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ULL) ^
                      (static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4FULL);
    h ^= h >> 33;
    h *= 0xFF51AFD7ED558CCDULL;
    h ^= h >> 33;
    h *= 0xC4CEB9FE1A85EC53ULL;
    h ^= h >> 33;
    return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;
  }
  std::uint64_t seed_;
};

struct TunnelSegment {
  Vec2 a, b;
  double floor_a_m, floor_b_m;  ///< floor height at a and b (linear in between)
  double half_width_m;          ///< at the floor
  double height_m;              ///< arch height above the floor at the axis
};
struct Chamber {
  Vec2 center;
  double radius_m, floor_m, height_m;
};

class TunnelCarver {
 public:
  TunnelCarver(const AlignedBox& bounds, double resolution_m, std::uint64_t noise_seed,
               double wall_noise_m)
      : grid_(bounds, resolution_m),
        noise_(noise_seed),
        noise_amp_(wall_noise_m),
        free_(static_cast<std::size_t>(grid_.numVoxels()), 0) {}

  void add(const TunnelSegment& s) {
    const double reach = s.half_width_m + noise_amp_ + grid_.resolution();
    AlignedBox box{Vec3(std::min(s.a.x(), s.b.x()) - reach, std::min(s.a.y(), s.b.y()) - reach,
                        std::min(s.floor_a_m, s.floor_b_m) - 0.01),
                   Vec3(std::max(s.a.x(), s.b.x()) + reach, std::max(s.a.y(), s.b.y()) + reach,
                        std::max(s.floor_a_m, s.floor_b_m) + s.height_m + 0.01)};
    const Vec2 ab = s.b - s.a;
    const double len2 = std::max(ab.squaredNorm(), 1e-12);
    carve(box, [&](const Vec3& p) {
      const double t = std::clamp((p.head<2>() - s.a).dot(ab) / len2, 0.0, 1.0);
      const double d = (p.head<2>() - (s.a + t * ab)).norm();
      const double floor = s.floor_a_m + t * (s.floor_b_m - s.floor_a_m);
      return arch(p, d, floor, s.half_width_m, s.height_m);
    });
  }
  void add(const Chamber& c) {
    const double reach = c.radius_m + noise_amp_ + grid_.resolution();
    AlignedBox box{Vec3(c.center.x() - reach, c.center.y() - reach, c.floor_m - 0.01),
                   Vec3(c.center.x() + reach, c.center.y() + reach, c.floor_m + c.height_m + 0.01)};
    carve(box, [&](const Vec3& p) {
      return arch(p, (p.head<2>() - c.center).norm(), c.floor_m, c.radius_m, c.height_m);
    });
  }
  /// Guarantees free space in a sphere (used around published props so they are not in rock).
  void clear(const Vec3& center, double radius_m) {
    AlignedBox box{center - Vec3::Constant(radius_m), center + Vec3::Constant(radius_m)};
    carve(box, [&](const Vec3& p) { return (p - center).norm() <= radius_m; });
  }
  bool isFree(const Vec3& p) const {
    const Index3 i = grid_.positionToIndex(p);
    return grid_.contains(i) && free_[static_cast<std::size_t>(grid_.indexToAddress(i))];
  }

  /// Height of the carved floor surface under (xy, near z_hint +- 0.6 m): the bottom of the lowest
  /// free voxel that has a solid voxel (or the grid boundary) below it.
  std::optional<double> floorHeight(const Vec2& xy, double z_hint) const {
    const double r = grid_.resolution();
    for (double z = z_hint - 0.6; z <= z_hint + 0.6; z += r) {
      const Vec3 p(xy.x(), xy.y(), z);
      const Index3 i = grid_.positionToIndex(p);
      if (!grid_.contains(i) || !free_[static_cast<std::size_t>(grid_.indexToAddress(i))]) continue;
      Index3 below = i;
      below.z() -= 1;
      if (grid_.contains(below) && free_[static_cast<std::size_t>(grid_.indexToAddress(below))])
        continue;
      return grid_.origin().z() + i.z() * r;
    }
    return std::nullopt;
  }

  /// Faces between free and solid voxels (outside the grid counts as solid).
  TriangleMesh surface() const {
    TriangleMesh mesh;
    const Index3 dims = grid_.dims();
    const double r = grid_.resolution();
    for (int x = 0; x < dims.x(); ++x) {
      for (int y = 0; y < dims.y(); ++y) {
        for (int z = 0; z < dims.z(); ++z) {
          const Index3 i(x, y, z);
          if (!free_[static_cast<std::size_t>(grid_.indexToAddress(i))]) continue;
          const Vec3 lo = grid_.origin() + i.cast<double>() * r;
          for (int axis = 0; axis < 3; ++axis) {
            for (int side = 0; side < 2; ++side) {
              Index3 n = i;
              n[axis] += side ? 1 : -1;
              if (grid_.contains(n) && free_[static_cast<std::size_t>(grid_.indexToAddress(n))])
                continue;
              appendVoxelFace(mesh, lo, r, axis, side, FaceNormal::kIntoVoxel);
            }
          }
        }
      }
    }
    return mesh;
  }

 private:
  bool arch(const Vec3& p, double d, double floor, double half_width, double height) const {
    if (p.z() < floor) return false;
    const double hw = half_width + noise_amp_ * noise_(0.8 * p.x(), 0.8 * p.y());
    if (hw <= 0) return false;
    const double u = d / hw, w = (p.z() - floor) / height;
    return u * u + w * w <= 1.0;
  }
  template <typename Inside>
  void carve(const AlignedBox& box, Inside inside) {
    const IndexBox ib = grid_.indexBoxOf(box);
    for (int x = ib.min.x(); x < ib.max.x(); ++x) {
      for (int y = ib.min.y(); y < ib.max.y(); ++y) {
        for (int z = ib.min.z(); z < ib.max.z(); ++z) {
          const Index3 i(x, y, z);
          auto& cell = free_[static_cast<std::size_t>(grid_.indexToAddress(i))];
          if (!cell && inside(grid_.indexToPosition(i))) cell = 1;
        }
      }
    }
  }

  GridGeometry grid_;
  ValueNoise noise_;
  double noise_amp_;
  std::vector<std::uint8_t> free_;
};

// ---------------------------------------------------------------------------------------------
// Layout checks of the floor families (earthquake-gen, office-gen).

/// True when nothing but `ground` lies within radius_m of the floor point `xy` at 0.3 m height
/// (where a prop or the target would stand).
inline bool isFloorClear(const CollisionChecker& checker, const Vec2& xy, double radius_m,
                         ObjectId ground) {
  const ObjectId near = checker.nearest(Vec3(xy.x(), xy.y(), 0.3), radius_m).object;
  return near == kNoObject || near == ground;
}

/// The acceptance rule of a floor layout: the target is hidden from the start and reachable at
/// 1 m flight height by a 0.3 m sphere (0.25 m cells).
inline bool isAcceptedFloorLayout(const Scene& scene, const Vec2& target_xy) {
  return !isTargetVisibleFrom(scene, scene.start.position_W) &&
         isReachable(scene, scene.start.position_W, Vec3(target_xy.x(), target_xy.y(), 1.0), 0.3,
                     0.25);
}

// ---------------------------------------------------------------------------------------------
// Semantic props: a box (or flat patch) with a marker cube, segmentation by marker as in the paper.

struct PropShape {
  Vec3 size;           ///< box extent [m]
  double marker_edge;  ///< marker cube edge [m]
  bool collision = true;
};

inline PropShape propShape(const std::string& label) {
  static const std::map<std::string, PropShape> shapes = {
      {"human", {Vec3(1.2, 0.45, 0.3), 0.2}},        {"blood", {Vec3(0.4, 0.4, 0.01), 0.2, false}},
      {"dog", {Vec3(0.7, 0.25, 0.45), 0.2}},         {"radio", {Vec3(0.25, 0.12, 0.3), 0.2}},
      {"helmet", {Vec3(0.3, 0.25, 0.2), 0.2}},       {"rubble", {Vec3(0.8, 0.6, 0.3), 0.25}},
      {"plant", {Vec3(0.3, 0.3, 0.8), 0.155}},       {"ball", {Vec3(0.3, 0.3, 0.3), 0.155}},
      {"toy", {Vec3(0.3, 0.3, 0.3), 0.155}},         {"chair", {Vec3(0.45, 0.45, 0.9), 0.2}},
      {"flashlight", {Vec3(0.25, 0.08, 0.08), 0.2}}, {"rope", {Vec3(0.6, 0.1, 0.05), 0.2}},
  };
  auto it = shapes.find(label);
  return it != shapes.end() ? it->second : PropShape{Vec3(0.4, 0.4, 0.4), 0.2};
}

/// Adds a labelled prop standing on `floor_z` at `xy` with yaw, its marker cube on top.
inline ObjectId addProp(Scene& scene, const std::string& name, const std::string& label,
                        const Vec2& xy, double floor_z, double yaw, bool target = false) {
  const PropShape shape = propShape(label);
  SceneObject obj{name, scene.labelValue(label), SegmentationMode::kMarker};
  obj.collision = shape.collision;
  const ObjectId id = scene.addObject(obj);
  scene.addMesh(id, makeBox(shape.size),
                placeYaw(Vec3(xy.x(), xy.y(), floor_z + 0.5 * shape.size.z()), yaw));
  scene.addMarkerCube(
      id, Vec3(xy.x(), xy.y(), floor_z + shape.size.z() + 0.5 * shape.marker_edge + 0.02),
      shape.marker_edge, yaw);
  if (target) scene.targets.push_back(id);
  return id;
}

/// Places clues by the rules. `candidate(rng)` proposes a floor point (x, y, floor z) in free
/// space; a proposal is accepted when the rule's distance holds and the prop's footprint is free
/// of the geometry placed so far.
inline void placeClues(Scene& scene, Random& rng, const Vec2& target_xy,
                       const std::vector<ClueRule>& rules,
                       const std::function<std::optional<Vec3>(Random&)>& candidate) {
  std::vector<std::pair<Vec2, double>> placed{{target_xy, 0.7}};
  for (const ClueRule& rule : rules) {
    for (int k = 0; k < rule.count; ++k) {
      bool done = false;
      for (int attempt = 0; attempt < 2000 && !done; ++attempt) {
        const auto c = candidate(rng);
        if (!c) continue;
        const Vec2 xy = c->head<2>();
        const double d = (xy - target_xy).norm();
        if (rule.max_distance_m > 0 && (d < rule.min_distance_m || d > rule.max_distance_m))
          continue;
        const double radius = 0.5 * propShape(rule.label).size.head<2>().norm();
        bool clash = false;
        for (const auto& [p, r] : placed) clash |= (p - xy).norm() < r + radius;
        if (clash) continue;
        addProp(scene, rule.label + "_" + std::to_string(k + 1), rule.label, xy, c->z(),
                rng.uniform(-kPi, kPi));
        placed.emplace_back(xy, radius);
        done = true;
      }
      if (!done) fail("scene '", scene.name, "': cannot place clue '", rule.label, "' by its rule");
    }
  }
}

// ---------------------------------------------------------------------------------------------

struct CaveTile {
  Vec2 center;
  double floor_m;
};

}  // namespace stem::sim::detail
