// The earthquake-gen family (scene_generators.h, docs/scenes.md).

#include "stem/sim/generator_parts.h"
#include "stem/sim/scene_generators.h"

namespace stem::sim {

using namespace detail;

// earthquake-gen: a 12 x 12 x 1.5 m collapsed-building floor.

Scene makeEarthquakeGen(std::uint64_t seed) {
  for (int attempt = 0; attempt < 50; ++attempt) {
    Random rng = Random(seed).split(static_cast<std::uint64_t>(attempt));
    Scene scene;
    scene.name = "earthquake-gen:" + std::to_string(seed);
    scene.description = "procedural earthquake floor (rooms, walls with gaps, rubble, clutter)";
    scene.map_bounds = {Vec3(-6, -6, -0.2), Vec3(6, 6, 1.6)};
    scene.exploration_box = {Vec3(-6, -6, 0), Vec3(6, 6, 1.5)};
    const double corner = 4.5;
    const Vec2 start_xy(rng.bernoulli(0.5) ? -corner : corner,
                        rng.bernoulli(0.5) ? -corner : corner);
    scene.start =
        Pose{Vec3(start_xy.x(), start_xy.y(), 1.0), std::atan2(-start_xy.y(), -start_xy.x())};
    scene.target_label = "human";
    const ObjectId ground =
        scene.addObject({"ground", scene.labelValue("ground"), SegmentationMode::kMarker});
    scene.addMesh(ground, makeBox(Vec3(13, 13, 0.05)), placeYaw(Vec3(0, 0, -0.025)));
    const double wall_h = 1.6, thick = 0.1;
    int wall_count = 0;
    auto wall = [&](const Vec2& a, const Vec2& b) {
      const Vec2 d = b - a;
      if (d.norm() < 0.2) return;
      const ObjectId w = scene.addObject({"wall_" + std::to_string(++wall_count),
                                          scene.labelValue("wall"), SegmentationMode::kMarker});
      const Vec2 c = 0.5 * (a + b);
      scene.addMesh(w, makeBox(Vec3(d.norm() + thick, thick, wall_h)),
                    placeYaw(Vec3(c.x(), c.y(), 0.5 * wall_h), std::atan2(d.y(), d.x())));
    };
    // 1. The target room, in the quadrant opposite the start: 3-4 m square, 1-2 doorways of 1.2 m.
    const Vec2 room_c(-start_xy.x() * rng.uniform(0.45, 0.75),
                      -start_xy.y() * rng.uniform(0.45, 0.75));
    const Vec2 half(rng.uniform(1.5, 2.0), rng.uniform(1.5, 2.0));
    const int doors = rng.bernoulli(0.5) ? 2 : 1;
    std::vector<int> door_side = {static_cast<int>(rng.uniformInt(0, 3))};
    if (doors == 2)
      door_side.push_back(static_cast<int>((door_side[0] + rng.uniformInt(1, 3)) % 4));
    const Vec2 corners[4] = {room_c + Vec2(-half.x(), -half.y()),
                             room_c + Vec2(half.x(), -half.y()), room_c + Vec2(half.x(), half.y()),
                             room_c + Vec2(-half.x(), half.y())};
    for (int side = 0; side < 4; ++side) {
      const Vec2 a = corners[side], b = corners[(side + 1) % 4];
      if (std::find(door_side.begin(), door_side.end(), side) == door_side.end()) {
        wall(a, b);
        continue;
      }
      const double len = (b - a).norm(), door = 1.2;
      const double at = rng.uniform(0.3, len - door - 0.3);
      const Vec2 dir = (b - a) / len;
      wall(a, a + at * dir);
      wall(a + (at + door) * dir, b);
    }
    // 2. Free walls with gaps (2-3), pillars (2-3), debris heaps (3-5), glass/clutter (3).
    const int free_walls = static_cast<int>(rng.uniformInt(2, 3));
    for (int i = 0; i < free_walls; ++i) {
      const Vec2 c(rng.uniform(-4.5, 4.5), rng.uniform(-4.5, 4.5));
      if ((c - start_xy).norm() < 2.0 || (c - room_c).norm() < 3.0) continue;
      const double yaw = rng.bernoulli(0.7) ? kPi / 2 * static_cast<double>(rng.uniformInt(0, 1))
                                            : rng.uniform(0, kPi);
      const double len = rng.uniform(2.0, 4.0), gap = rng.uniform(0.9, 1.4);
      const Vec2 dir(std::cos(yaw), std::sin(yaw));
      const double g = rng.uniform(-0.5 * len + 0.3, 0.5 * len - 0.3 - gap);
      wall(c - 0.5 * len * dir, c + g * dir);
      wall(c + (g + gap) * dir, c + 0.5 * len * dir);
    }
    auto farFromStart = [&](const Vec2& p, double r) { return (p - start_xy).norm() > r; };
    const int pillars = static_cast<int>(rng.uniformInt(2, 3));
    for (int i = 0; i < pillars; ++i) {
      const Vec2 c(rng.uniform(-5, 5), rng.uniform(-5, 5));
      if (!farFromStart(c, 1.5)) continue;
      const ObjectId p = scene.addObject({"pillar_" + std::to_string(i + 1)});
      scene.addMesh(p, makeCylinder(0.15, 2.1), placeYaw(Vec3(c.x(), c.y(), 1.05)));
    }
    const int heaps = static_cast<int>(rng.uniformInt(3, 5));
    for (int i = 0; i < heaps; ++i) {
      const Vec2 c(rng.uniform(-5, 5), rng.uniform(-5, 5));
      if (!farFromStart(c, 1.5) || (c - room_c).norm() < 0.5 * half.minCoeff()) continue;
      const ObjectId d = scene.addObject({"debris_" + std::to_string(i + 1)});
      const Vec3 size(rng.uniform(0.6, 1.2), rng.uniform(0.5, 1.0), rng.uniform(0.2, 0.4));
      scene.addMesh(d, makeBox(size),
                    placeYaw(Vec3(c.x(), c.y(), 0.5 * size.z()), rng.uniform(0, kPi)));
    }
    // 3. The target inside the room, 0.5 m from its walls, lying at a random yaw.
    const Vec2 target_xy(room_c.x() + rng.uniform(-half.x() + 0.8, half.x() - 0.8),
                         room_c.y() + rng.uniform(-half.y() + 0.8, half.y() - 0.8));
    addProp(scene, "human", "human", target_xy, 0.0, rng.uniform(-kPi, kPi), true);
    // 4. Clues by the rules: candidates anywhere on the floor inside the box.
    auto candidate = [&](Random& r) -> std::optional<Vec3> {
      return Vec3(r.uniform(-5.6, 5.6), r.uniform(-5.6, 5.6), 0.0);
    };
    std::vector<ClueRule> rules = defaultClueRules();
    try {
      // Props must not intersect geometry: reject candidates closer than 0.35 m to it.
      const CollisionChecker before(scene);
      auto clear_candidate = [&](Random& r) -> std::optional<Vec3> {
        const Vec3 c = *candidate(r);
        if ((c.head<2>() - start_xy).norm() < 1.0) return std::nullopt;
        if (!isFloorClear(before, c.head<2>(), 0.45, ground)) return std::nullopt;
        return c;
      };
      placeClues(scene, rng, target_xy, rules, clear_candidate);
    } catch (const Error&) {
      continue;  // next attempt
    }
    // 5. Acceptance: target hidden from the start and reachable at flight height.
    if (isAcceptedFloorLayout(scene, target_xy)) return scene;
  }
  fail("earthquake-gen: seed ", seed, ": no valid layout in 50 attempts");
}

// ---------------------------------------------------------------------------------------------

}  // namespace stem::sim
