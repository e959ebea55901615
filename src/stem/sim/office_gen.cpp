// The office-gen family (scene_generators.h, docs/scenes.md): a 30 x 30 x 2.5 m office floor of
// corridors and rooms, the size of the exploration benchmarks' office worlds.

#include "stem/sim/generator_parts.h"
#include "stem/sim/scene_generators.h"

namespace stem::sim {

using namespace detail;

namespace {

constexpr double kHalfSizeM = 15.0;     ///< the floor is [-15, 15]^2 m
constexpr double kWallHeightM = 2.6;    ///< walls reach the top of the map
constexpr double kWallThickM = 0.1;     ///< wall thickness [m]
constexpr double kCorridorHalfM = 1.0;  ///< corridors are 2 m wide
constexpr double kDoorM = 1.0;          ///< door width [m]

/// A row of rooms: x in [x0, x1], y between the corridor side y_door and the back side y_back.
struct RoomRow {
  double x0, x1, y_door, y_back;
};

/// One room of a row: its x extent and the door's centre on the corridor wall.
struct Room {
  double x0, x1, y_door, y_back, door_x;
  Vec2 centre() const { return Vec2(0.5 * (x0 + x1), 0.5 * (y_door + y_back)); }
};

class OfficeBuilder {
 public:
  OfficeBuilder(Scene& scene, Random& rng) : scene_(scene), rng_(rng) {}

  void wall(const Vec2& a, const Vec2& b) {
    const Vec2 d = b - a;
    if (d.norm() < 0.2) return;
    const ObjectId w = scene_.addObject(
        {"wall_" + std::to_string(++walls_), scene_.labelValue("wall"), SegmentationMode::kMarker});
    const Vec2 c = 0.5 * (a + b);
    scene_.addMesh(w, makeBox(Vec3(d.norm() + kWallThickM, kWallThickM, kWallHeightM)),
                   placeYaw(Vec3(c.x(), c.y(), 0.5 * kWallHeightM), std::atan2(d.y(), d.x())));
  }

  /// A wall along x at height y from x0 to x1 with door gaps of kDoorM centred at `doors`.
  void wallWithDoors(double y, double x0, double x1, std::vector<double> doors) {
    std::sort(doors.begin(), doors.end());
    double from = x0;
    for (const double d : doors) {
      wall(Vec2(from, y), Vec2(d - 0.5 * kDoorM, y));
      from = d + 0.5 * kDoorM;
    }
    wall(Vec2(from, y), Vec2(x1, y));
  }

  /// Splits a row into rooms 3.5 to 5.5 m wide, builds its corridor wall with one door per room
  /// and the partitions (a quarter of them with a door to the neighbour).
  std::vector<Room> buildRow(const RoomRow& row) {
    std::vector<double> cuts{row.x0};
    while (row.x1 - cuts.back() > 7.0) cuts.push_back(cuts.back() + rng_.uniform(3.5, 5.5));
    cuts.push_back(row.x1);
    std::vector<Room> rooms;
    std::vector<double> doors;
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      const double x0 = cuts[i], x1 = cuts[i + 1];
      const double door_x = rng_.uniform(x0 + 0.4 + 0.5 * kDoorM, x1 - 0.4 - 0.5 * kDoorM);
      rooms.push_back({x0, x1, row.y_door, row.y_back, door_x});
      doors.push_back(door_x);
    }
    wallWithDoors(row.y_door, row.x0, row.x1, doors);
    const double y_lo = std::min(row.y_door, row.y_back), y_hi = std::max(row.y_door, row.y_back);
    for (std::size_t i = 1; i + 1 < cuts.size(); ++i) {
      if (rng_.bernoulli(0.25) && y_hi - y_lo > 2.0) {
        const double at = rng_.uniform(y_lo + 0.4, y_hi - 0.4 - kDoorM);
        wall(Vec2(cuts[i], y_lo), Vec2(cuts[i], at));
        wall(Vec2(cuts[i], at + kDoorM), Vec2(cuts[i], y_hi));
      } else {
        wall(Vec2(cuts[i], y_lo), Vec2(cuts[i], y_hi));
      }
    }
    return rooms;
  }

  /// Desks (1-3 per room) and sometimes a cabinet, 0.6 m from the walls and clear of the door.
  void furnish(const Room& room) {
    const double y_lo = std::min(room.y_door, room.y_back),
                 y_hi = std::max(room.y_door, room.y_back);
    const Vec2 door(room.door_x, room.y_door);
    const int desks = static_cast<int>(rng_.uniformInt(1, 3));
    for (int k = 0; k < desks + 1; ++k) {
      const bool cabinet = k == desks;
      if (cabinet && !rng_.bernoulli(0.5)) break;
      const Vec3 size = cabinet ? Vec3(1.0, 0.5, 1.8) : Vec3(1.4, 0.7, 0.75);
      for (int attempt = 0; attempt < 20; ++attempt) {
        const Vec2 c(rng_.uniform(room.x0 + 0.6 + 0.7, room.x1 - 0.6 - 0.7),
                     rng_.uniform(y_lo + 0.6 + 0.7, y_hi - 0.6 - 0.7));
        if ((c - door).norm() < 1.8) continue;
        const ObjectId id =
            scene_.addObject({(cabinet ? "cabinet_" : "desk_") + std::to_string(++furniture_)});
        scene_.addMesh(id, makeBox(size),
                       placeYaw(Vec3(c.x(), c.y(), 0.5 * size.z()),
                                kPi / 2 * static_cast<double>(rng_.uniformInt(0, 1))));
        break;
      }
    }
  }

 private:
  Scene& scene_;
  Random& rng_;
  int walls_ = 0, furniture_ = 0;
};

}  // namespace

Scene makeOfficeGen(std::uint64_t seed) {
  constexpr double h = kHalfSizeM;
  for (int attempt = 0; attempt < 50; ++attempt) {
    Random rng = Random(seed).split(static_cast<std::uint64_t>(attempt));
    Scene scene;
    scene.name = "office-gen:" + std::to_string(seed);
    scene.description = "procedural 30 x 30 m office floor (corridors, rooms with doors, desks)";
    scene.map_bounds = {Vec3(-h, -h, -0.2), Vec3(h, h, kWallHeightM)};
    scene.exploration_box = {Vec3(-h, -h, 0), Vec3(h, h, 2.5)};
    scene.target_label = "human";
    const ObjectId ground =
        scene.addObject({"ground", scene.labelValue("ground"), SegmentationMode::kMarker});
    scene.addMesh(ground, makeBox(Vec3(2 * h + 1, 2 * h + 1, 0.05)), placeYaw(Vec3(0, 0, -0.025)));
    OfficeBuilder b(scene, rng);
    // 1. Outer walls, one corridor along y at x = cx and two along x at y = cy1 < 0 < cy2.
    const double e = h - 0.5 * kWallThickM;
    b.wall(Vec2(-e, -e), Vec2(e, -e));
    b.wall(Vec2(e, -e), Vec2(e, e));
    b.wall(Vec2(e, e), Vec2(-e, e));
    b.wall(Vec2(-e, e), Vec2(-e, -e));
    const double cx = rng.uniform(-3, 3), cy1 = rng.uniform(-7, -5), cy2 = rng.uniform(5, 7);
    const double c = kCorridorHalfM, mid = 0.5 * (cy1 + cy2);
    // 2. Four rows of rooms on each side of the long corridor: the outer rows open onto the
    // cross corridors, the two middle rows (back to back) onto the cross corridors as well.
    std::vector<Room> rooms;
    for (const bool west : {true, false}) {
      const double x0 = west ? -e : cx + c, x1 = west ? cx - c : e;
      for (const RoomRow& row : {RoomRow{x0, x1, cy1 - c, -e}, RoomRow{x0, x1, cy1 + c, mid},
                                 RoomRow{x0, x1, cy2 - c, mid}, RoomRow{x0, x1, cy2 + c, e}}) {
        for (const Room& room : b.buildRow(row)) rooms.push_back(room);
      }
      // The rows' ends along the long corridor (closed), and the back-to-back wall.
      const double x_end = west ? x1 : x0;
      b.wall(Vec2(x_end, -e), Vec2(x_end, cy1 - c));
      b.wall(Vec2(x_end, cy1 + c), Vec2(x_end, cy2 - c));
      b.wall(Vec2(x_end, cy2 + c), Vec2(x_end, e));
      b.wall(Vec2(x0, mid), Vec2(x1, mid));
    }
    for (const Room& room : rooms) b.furnish(room);
    // 3. Start at a crossing of the corridors, looking along the long corridor to the centre.
    const double start_y = rng.bernoulli(0.5) ? cy1 : cy2;
    scene.start = Pose{Vec3(cx, start_y, 1.0), start_y < 0 ? kPi / 2 : -kPi / 2};
    const Vec2 start_xy = scene.start.position_W.head<2>();
    // 4. The target in a room at least 10 m from the start, 0.8 m from its walls.
    std::vector<const Room*> far;
    for (const Room& room : rooms) {
      if ((room.centre() - start_xy).norm() >= 10.0) far.push_back(&room);
    }
    if (far.empty()) continue;
    const Room& target_room = *far[static_cast<std::size_t>(
        rng.uniformInt(0, static_cast<std::int64_t>(far.size()) - 1))];
    const double y_lo = std::min(target_room.y_door, target_room.y_back);
    const double y_hi = std::max(target_room.y_door, target_room.y_back);
    const Vec2 target_xy(rng.uniform(target_room.x0 + 0.8, target_room.x1 - 0.8),
                         rng.uniform(y_lo + 0.8, y_hi - 0.8));
    // 5. Clues by the rules; props keep 0.45 m from the geometry (the target included).
    try {
      const CollisionChecker before(scene);
      if (!isFloorClear(before, target_xy, 0.6, ground)) continue;  // a desk is in the way
      addProp(scene, "human", "human", target_xy, 0.0, rng.uniform(-kPi, kPi), true);
      auto clear_candidate = [&](Random& r) -> std::optional<Vec3> {
        const Vec3 p(r.uniform(-h + 0.6, h - 0.6), r.uniform(-h + 0.6, h - 0.6), 0.0);
        if ((p.head<2>() - start_xy).norm() < 1.0) return std::nullopt;
        if (!isFloorClear(before, p.head<2>(), 0.45, ground)) return std::nullopt;
        return p;
      };
      placeClues(scene, rng, target_xy, defaultClueRules(), clear_candidate);
    } catch (const Error&) {
      continue;  // next attempt
    }
    // 6. Acceptance: target hidden from the start and reachable at flight height.
    if (isAcceptedFloorLayout(scene, target_xy)) return scene;
  }
  fail("office-gen: seed ", seed, ": no valid layout in 50 attempts");
}

}  // namespace stem::sim
