#include "stem/sim/scene_generators.h"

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
#include "stem/sim/scene_loader.h"

namespace stem::sim {

namespace {

Transform placeYaw(const Vec3& p, double yaw = 0.0) {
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
              addFace(mesh, lo, r, axis, side);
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
  static void addFace(TriangleMesh& mesh, const Vec3& lo, double r, int axis, int side) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    Vec3 base = lo;
    base[axis] += side ? r : 0.0;
    Vec3 du = Vec3::Zero(), dv = Vec3::Zero();
    du[u] = r;
    dv[v] = r;
    const auto o = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(base);
    mesh.vertices.push_back(base + du);
    mesh.vertices.push_back(base + du + dv);
    mesh.vertices.push_back(base + dv);
    // Normal into the free voxel: -axis for side 1, +axis for side 0 (du x dv = +axis).
    if (side) {
      mesh.triangles.push_back({o, o + 2, o + 1});
      mesh.triangles.push_back({o, o + 3, o + 2});
    } else {
      mesh.triangles.push_back({o, o + 1, o + 2});
      mesh.triangles.push_back({o, o + 2, o + 3});
    }
  }

  GridGeometry grid_;
  ValueNoise noise_;
  double noise_amp_;
  std::vector<std::uint8_t> free_;
};

// ---------------------------------------------------------------------------------------------
// Semantic props: a box (or flat patch) with a marker cube, segmentation by marker as in the paper.

struct PropShape {
  Vec3 size;           ///< box extent [m]
  double marker_edge;  ///< marker cube edge [m]
  bool collision = true;
};

PropShape propShape(const std::string& label) {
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
ObjectId addProp(Scene& scene, const std::string& name, const std::string& label, const Vec2& xy,
                 double floor_z, double yaw, bool target = false) {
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
void placeClues(Scene& scene, Random& rng, const Vec2& target_xy,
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

}  // namespace

std::vector<ClueRule> defaultClueRules() {
  return {{"blood", 2, 0.4, 1.5},  {"dog", 1, 1.0, 3.0},    {"radio", 1, 1.0, 3.0},
          {"helmet", 1, 0.5, 2.5}, {"rubble", 3, 2.0, 5.0}, {"plant", 1, 0, 0},
          {"ball", 1, 0, 0},       {"toy", 1, 0, 0},        {"chair", 1, 0, 0}};
}

std::vector<std::string> builtinSceneNames() {
  return {"earthquake", "cave", "earthquake-gen", "cave-gen"};
}

namespace {
bool splitSeed(const std::string& name, std::string& base, std::uint64_t& seed) {
  base = name;
  seed = 0;
  const auto colon = name.find(':');
  if (colon == std::string::npos) return true;
  base = name.substr(0, colon);
  const std::string digits = name.substr(colon + 1);
  if (digits.empty() || digits.size() > 18 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return false;
  }
  seed = std::stoull(digits);
  return true;
}
}  // namespace

bool isBuiltinScene(const std::string& name) {
  std::string base;
  std::uint64_t seed;
  if (!splitSeed(name, base, seed)) return false;
  if (base == "earthquake-gen" || base == "cave-gen") return true;
  return name == "earthquake" || name == "cave";
}

std::string builtinSceneDirectory() { return dataDirectory() + "/scenes"; }

Scene builtinScene(const std::string& name) {
  std::string base;
  std::uint64_t seed = 0;
  if (!splitSeed(name, base, seed))
    fail("scene '", name, "': the seed after ':' must be a non-negative integer");
  if (name == "earthquake") return loadSceneYaml(builtinSceneDirectory() + "/earthquake.yaml");
  if (name == "cave") return makeCaveScene();
  if (base == "earthquake-gen") return makeEarthquakeGen(seed);
  if (base == "cave-gen") return makeCaveGen(seed);
  std::string names;
  for (const auto& n : builtinSceneNames()) names += (names.empty() ? "" : ", ") + n;
  fail("unknown built-in scene '", name, "' (accepted: ", names, "; the -gen families take :SEED)");
}

Scene generateScene(const std::string& type, std::uint64_t seed) {
  if (type == "cave") return makeCaveScene();
  if (type == "earthquake-gen") return makeEarthquakeGen(seed);
  if (type == "cave-gen") return makeCaveGen(seed);
  fail("unknown generator type '", type, "' (accepted: cave, earthquake-gen, cave-gen)");
}

// ---------------------------------------------------------------------------------------------
// The paper's cave section (stem_original.md 7.2).

Scene makeCaveScene() {
  Scene scene;
  scene.name = "cave";
  scene.description =
      "Paper's cave section: SubT cave tiles at 7.5 m pitch (procedural closed tunnels 3 m wide, "
      "2.6 m high), sitting human in the south tunnel, blood/dog/flashlight/radio/helmet markers; "
      "30 x 30 x 3 m map";
  scene.map_bounds = {Vec3(-1.0, -15.0, -0.2), Vec3(29.0, 15.0, 2.8)};
  scene.exploration_box = {Vec3(-1.0, -15.0, 0.0), Vec3(29.0, 15.0, 2.0)};
  scene.start = Pose{Vec3(0.0, 0.0, 1.0), 0.0};  // (0, 0, 0.05) after the 1 m take-off
  scene.target_label = "human";

  const double floor = -0.2, half_width = 1.5, height = 2.6, pitch = 7.5;
  // The carving grid covers the map plus the starting-area tile west of it.
  TunnelCarver carver({Vec3(-8.0, -15.0, -0.2), Vec3(29.0, 15.0, 2.8)}, 0.2, 0x5EEDCAFEULL, 0.2);
  auto tunnel = [&](Vec2 a, Vec2 b, double fa = -0.2, double fb = -0.2) {
    carver.add(TunnelSegment{a, b, fa, fb, half_width, height});
  };
  // Tile connections from the published tile list (centres, world frame).
  tunnel({-4, 0}, {3.5, 0});  // starting area -> straight-02
  tunnel({3.5, 0}, {11, 0});  // straight-02 -> 3-way (11, 0)
  tunnel({11, 0}, {11, 7.5});
  tunnel({11, 7.5}, {18.5, 7.5});  // corner-02
  tunnel({11, 0}, {11, -7.5});     // straight-05
  tunnel({11, -7.5}, {11, -15});
  tunnel({11, -15}, {18.5, -15});  // corner-01
  tunnel({18.5, 7.5}, {18.5, 0});  // straight-02 (18.5, 0)
  tunnel({18.5, 0}, {18.5, -7.5});
  tunnel({18.5, -7.5}, {18.5, -15});
  tunnel({18.5, 7.5}, {18.5, 15});                       // straight-02 (18.5, 15), leaves the map
  tunnel({18.5, -7.5}, {26, -7.5}, floor, floor);        // to the elevation tile
  tunnel({26, -7.5}, {29.5, -7.5}, floor, floor + 0.5);  // elevation: rises 1 m over a tile
  tunnel({18.5, -15}, {26, -15});                 // corner-01 (26, -15), turns south out of the map
  carver.add(Chamber{{-4, 0}, 3.2, floor, 3.0});  // starting area
  for (const Vec2& c : {Vec2(11, 0), Vec2(18.5, 7.5), Vec2(18.5, -7.5), Vec2(18.5, -15)}) {
    carver.add(Chamber{c, 2.75, floor, height});  // 3-way junctions
  }
  (void)pitch;
  // Published prop and marker positions get 0.45 m of clearance so none is inside rock.
  const std::vector<Vec3> published = {
      {10.355, -6.462, 0.1},   {9.957, -6.077, 0.565},  {10.963, -6.257, 0.596},
      {10.998, -0.371, 0.453}, {12.264, -3.719, 0.679}, {9.771, -4.359, 0.549},
      {11.281, -2.962, 0.945}, {13.061, -0.803, 0.717}, {9.736, 1.382, 0.452},
      {13.3, -1.0, 0.4},       {9.665, -4.462, 0.2},    {12.327, -3.625, 0.2},
      {11.10, -2.60, 0.88},    {10.69, -2.91, 0.80},    {9.78, -5.95, 0.3},
      {10.50, -5.20, 1.13},    {10.49, -4.46, 0.3},     {13.40, 8.94, 0.3},
      {11.208, -0.404, 0.136}, {9.732, 1.434, 0.1},     {19.78, -1.01, 0.3},
      {12.85, -13.78, 0.2}};
  for (const Vec3& p : published) carver.clear(p, 0.45);

  const ObjectId rock =
      scene.addObject({"cave_rock", scene.labelValue("wall"), SegmentationMode::kMarker});
  scene.addMesh(rock, carver.surface());

  auto box = [&](const std::string& name, const std::string& label, const Vec3& size,
                 const Vec3& center, double yaw, bool collision = true) {
    SceneObject o{name, label.empty() ? kBackground : scene.labelValue(label),
                  SegmentationMode::kMarker};
    o.collision = collision;
    const ObjectId id = scene.addObject(o);
    scene.addMesh(id, makeBox(size), placeYaw(center, yaw));
    return id;
  };
  auto marker = [&](const std::string& name, const std::string& label, const Vec3& c) {
    SceneObject o{name, scene.labelValue(label), SegmentationMode::kMarker};
    const ObjectId id = scene.addObject(o);
    scene.addMarkerCube(id, c, 0.2);
    return id;
  };
  // Target: rescue randy sitting x 0.35 (absent) -> a 1.0 x 0.4 x 0.6 m box under its two markers.
  const ObjectId human =
      box("human_2_clone", "human", Vec3(1.0, 0.4, 0.6), Vec3(10.46, -6.167, 0.1), -0.177);
  scene.addMarkerCube(human, Vec3(9.957, -6.077, 0.565), 0.2);
  scene.addMarkerCube(human, Vec3(10.963, -6.257, 0.596), 0.2);
  scene.targets.push_back(human);
  // Clues with their markers (published ids; marker_19_1 is textured as id 2 = helmet).
  const ObjectId spill =
      box("coffee_spill", "blood", Vec3(0.4, 0.4, 0.01), Vec3(11.208, -0.404, -0.19), 0.0, false);
  scene.addMarkerCube(spill, Vec3(10.998, -0.371, 0.453), 0.2);
  const ObjectId dog1 = box("dog_1", "dog", Vec3(0.7, 0.25, 0.45), Vec3(9.665, -4.462, 0.025), 1.2);
  scene.addMarkerCube(dog1, Vec3(9.771, -4.359, 0.549), 0.2);
  const ObjectId dog2 =
      box("dog_2", "dog", Vec3(0.7, 0.25, 0.45), Vec3(12.327, -3.625, 0.025), -0.4);
  scene.addMarkerCube(dog2, Vec3(12.264, -3.719, 0.679), 0.2);
  marker("marker_10_1", "flashlight", Vec3(11.281, -2.962, 0.945));
  const ObjectId radio = box("radios", "radio", Vec3(0.5, 0.3, 0.3), Vec3(13.3, -1.0, -0.05), 0.3);
  scene.addMarkerCube(radio, Vec3(13.061, -0.803, 0.717), 0.2);
  const ObjectId rope =
      box("climbing_rope", "helmet", Vec3(0.6, 0.15, 0.1), Vec3(9.732, 1.434, -0.15), 0.819);
  scene.addMarkerCube(rope, Vec3(9.736, 1.382, 0.452), 0.2);
  // Unlabelled props (no markers in the original).
  const std::vector<Vec3> helmets = {{11.10, -2.60, 0.88}, {10.69, -2.91, 0.80},
                                     {9.78, -5.95, -0.1},  {10.50, -5.20, 1.13},
                                     {10.49, -4.46, -0.1}, {13.40, 8.94, -0.1}};
  for (std::size_t i = 0; i < helmets.size(); ++i) {
    box("caving_helmet_" + std::to_string(i + 1), "", Vec3(0.3, 0.25, 0.2), helmets[i], 0.0);
  }
  box("backpack", "", Vec3(0.35, 0.25, 0.5), Vec3(19.78, -1.01, 0.05), 0.0);
  box("rescue_randy_extra", "", Vec3(0.5, 0.5, 0.6), Vec3(12.85, -13.78, 0.1), 0.0);
  box("cone_1", "", Vec3(0.15, 0.15, 0.25), Vec3(12.38, 2.90, -0.075), 0.0, false);
  box("cone_2", "", Vec3(0.15, 0.15, 0.25), Vec3(12.14, 3.24, -0.075), 0.0, false);
  box("base_station", "", Vec3(1.2, 1.2, 1.4), Vec3(-6.4, 0.0, 0.5), 0.0);
  return scene;
}

// ---------------------------------------------------------------------------------------------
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
        const auto n = before.nearest(Vec3(c.x(), c.y(), 0.3), 0.45);
        if (n.object != kNoObject && n.object != ground) return std::nullopt;
        return c;
      };
      placeClues(scene, rng, target_xy, rules, clear_candidate);
    } catch (const Error&) {
      continue;  // next attempt
    }
    // 5. Acceptance: target hidden from the start and reachable at flight height.
    if (isTargetVisibleFrom(scene, scene.start.position_W)) continue;
    if (!isReachable(scene, scene.start.position_W, Vec3(target_xy.x(), target_xy.y(), 1.0), 0.3,
                     0.25))
      continue;
    return scene;
  }
  fail("earthquake-gen: seed ", seed, ": no valid layout in 50 attempts");
}

// ---------------------------------------------------------------------------------------------
// cave-gen: branching tunnels on a 7.5 m lattice with height changes.

Scene makeCaveGen(std::uint64_t seed) {
  for (int attempt = 0; attempt < 50; ++attempt) {
    Random rng = Random(seed).split(static_cast<std::uint64_t>(attempt));
    Scene scene;
    scene.name = "cave-gen:" + std::to_string(seed);
    scene.description = "procedural cave (branching tunnels 2.6-3.2 m wide with height changes)";
    scene.map_bounds = {Vec3(-4, -13, -0.2), Vec3(26, 13, 3.4)};
    scene.exploration_box = {Vec3(-4, -13, 0), Vec3(26, 13, 2.6)};
    scene.target_label = "human";
    const double pitch = 7.5;
    const int nx = 4, ny = 3;  // lattice nodes i in [0, 3] (x = 7.5 i), j in [-1, 1] (y = 7.5 j)
    auto nodeId = [&](int i, int j) { return i * ny + (j + 1); };
    std::vector<double> floor(nx * ny, 0.0);
    std::vector<std::vector<int>> adj(nx * ny);
    // Random spanning tree from the start node (0, 0) by randomized Prim, then 1-2 extra loops.
    std::vector<char> in_tree(nx * ny, 0);
    std::vector<std::pair<int, int>> edges, frontier;
    auto neighbours = [&](int n) {
      std::vector<int> out;
      const int i = n / ny, j = n % ny - 1;
      if (i > 0) out.push_back(nodeId(i - 1, j));
      if (i + 1 < nx) out.push_back(nodeId(i + 1, j));
      if (j > -1) out.push_back(nodeId(i, j - 1));
      if (j < 1) out.push_back(nodeId(i, j + 1));
      return out;
    };
    const int start_node = nodeId(0, 0);
    in_tree[start_node] = 1;
    for (int m : neighbours(start_node)) frontier.emplace_back(start_node, m);
    const int target_tree_size = static_cast<int>(rng.uniformInt(8, nx * ny));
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
    const int loops = static_cast<int>(rng.uniformInt(0, 2));
    for (int l = 0; l < loops; ++l) {
      const int a = static_cast<int>(rng.uniformInt(0, nx * ny - 1));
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
    auto pos = [&](int n) { return Vec2(pitch * (n / ny), pitch * (n % ny - 1)); };
    TunnelCarver carver({scene.map_bounds.min, scene.map_bounds.max}, 0.2, rng.engine()(), 0.25);
    std::vector<double> half_width(edges.size());
    for (std::size_t e = 0; e < edges.size(); ++e) {
      half_width[e] = rng.uniform(1.3, 1.6);
      const auto [a, b] = edges[e];
      carver.add(
          TunnelSegment{pos(a), pos(b), floor[a], floor[b], half_width[e], rng.uniform(2.3, 2.7)});
    }
    for (int n = 0; n < nx * ny; ++n) {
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
    std::vector<int> hops(nx * ny, -1);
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
  fail("cave-gen: seed ", seed, ": no valid layout in 50 attempts");
}

}  // namespace stem::sim
