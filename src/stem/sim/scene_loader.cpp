#include "stem/sim/scene_loader.h"

#include <cmath>
#include <filesystem>
#include <set>

#include "stem/core/config.h"
#include "stem/core/error.h"
#include "stem/sim/mesh_loader.h"
#include "stem/sim/pcd_loader.h"
#include "stem/sim/scene_generators.h"
#include "stem/sim/sdf_loader.h"

namespace stem::sim {

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void requireFinite(double value, const ConfigNode& node, const std::string& key) {
  if (!std::isfinite(value)) fail(node.where(key), ": must be finite, got ", value);
}
void requireFinite(const Vec3& value, const ConfigNode& node, const std::string& key) {
  if (!value.allFinite()) fail(node.where(key), ": must be finite, got [", value.transpose(), "]");
}

/// Pose map {position: [x, y, z], rpy: [roll, pitch, yaw]} or {position, yaw}; rotation
/// R = Rz(yaw) Ry(pitch) Rx(roll) (the SDF convention).
Transform readPose(ConfigNode node) {
  Vec3 position = Vec3::Zero();
  Vec3 rpy = Vec3::Zero();
  node.readVec3("position", position);
  requireFinite(position, node, "position");
  const bool has_rpy = node.readVec3("rpy", rpy);
  requireFinite(rpy, node, "rpy");
  double yaw = 0;
  if (node.read("yaw", yaw)) {
    if (has_rpy) fail(node.where("yaw"), ": give either 'rpy' or 'yaw', not both");
    requireFinite(yaw, node, "yaw");
    rpy.z() = yaw;
  }
  node.finish();
  Transform T = Transform::Identity();
  T.linear() =
      (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
       Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
          .toRotationMatrix();
  T.translation() = position;
  return T;
}

Transform readOptionalPose(ConfigNode& parent, const std::string& key) {
  auto child = parent.child(key);
  return child ? readPose(*child) : Transform::Identity();
}

AlignedBox readBox(ConfigNode node) {
  AlignedBox box;
  box.min = Vec3::Constant(std::nan(""));
  box.max = box.min;
  if (!node.readVec3("min", box.min)) fail(node.where("min"), ": required key is missing");
  if (!node.readVec3("max", box.max)) fail(node.where("max"), ": required key is missing");
  node.finish();
  if (!box.isValid()) {
    fail(node.source(), ": ", node.path(), ": min [", box.min.transpose(), "] and max [",
         box.max.transpose(), "] must be finite with max > min on every axis");
  }
  return box;
}

Vec3 readScale(ConfigNode& node, const std::string& key) {
  Vec3 scale = Vec3::Ones();
  if (node.isScalar(key)) {
    double s = 1;
    node.read(key, s);
    scale = Vec3::Constant(s);
  } else {
    node.readVec3(key, scale);
  }
  requireFinite(scale, node, key);
  if ((scale.array() == 0).any()) fail(node.where(key), ": scale must be non-zero on every axis");
  return scale;
}

Scene loadNonYaml(const std::string& path, const SceneLoadOptions& options,
                  SceneLoadReport* report);

/// One YAML file and its includes. `options` are the caller's; a file's own `search_path` and
/// `label_map` keys change them for that file's meshes and includes (see docs/scenes.md).
struct Parser {
  SceneLoadReport* report;
  std::vector<std::string> stack;  // files being parsed (cycle detection)

  void warn(const std::string& message) {
    if (report) report->warnings.push_back(message);
  }

  /// `file` as given when absolute, else the first of base_dir/file and <search dir>/file that
  /// exists (base_dir/file when none does). Relative results stay relative to the working
  /// directory.
  static std::string resolve(const std::string& file, const std::string& base_dir,
                             const SceneLoadOptions& options) {
    if (fs::path(file).is_absolute()) return file;
    std::vector<std::string> dirs{base_dir};
    dirs.insert(dirs.end(), options.search_path.begin(), options.search_path.end());
    std::error_code ec;
    for (const auto& dir : dirs) {
      const fs::path candidate = fs::path(dir) / file;
      if (fs::exists(candidate, ec)) return candidate.lexically_normal().string();
    }
    return (fs::path(base_dir) / file).lexically_normal().string();
  }

  /// A string or a list of strings at `key` (empty when absent).
  static std::vector<std::string> stringList(ConfigNode& node, const std::string& key) {
    std::vector<std::string> out;
    if (node.isScalar(key)) {
      out.push_back(node.require<std::string>(key));
    } else {
      out = node.scalarList(key, "expected a file name or a list of them");
    }
    for (const auto& text : out) {
      if (text.empty()) fail(node.where(key), ": file names must not be empty");
    }
    return out;
  }

  /// The options for this file's meshes and includes: its `search_path` directories (relative to
  /// the file) are searched after the file's own directory and before the caller's; its
  /// `label_map` (relative to the file) replaces the caller's.
  static SceneLoadOptions fileOptions(ConfigNode& root, const std::string& base_dir,
                                      const SceneLoadOptions& caller) {
    SceneLoadOptions local = caller;
    std::vector<std::string> dirs;
    std::error_code ec;
    for (const auto& dir : stringList(root, "search_path")) {
      const fs::path p = fs::path(dir).is_absolute() ? fs::path(dir) : fs::path(base_dir) / dir;
      if (!fs::is_directory(p, ec))
        fail(root.where("search_path"), ": '", dir, "' is not a directory (looked for '",
             p.string(), "')");
      dirs.push_back(p.lexically_normal().string());
    }
    local.search_path.insert(local.search_path.begin(), dirs.begin(), dirs.end());
    std::string label_map;
    if (root.read("label_map", label_map)) {
      if (label_map.empty()) fail(root.where("label_map"), ": must not be empty");
      const std::string path = resolve(label_map, base_dir, SceneLoadOptions{});
      if (!fs::is_regular_file(path, ec))
        fail(root.where("label_map"), ": label map '", label_map, "' not found (looked for '", path,
             "')");
      local.label_map_file = path;
    }
    return local;
  }

  void parseShape(Scene& scene, ObjectId id, ConfigNode node, const Transform& T_W_O,
                  const std::string& base_dir, const SceneLoadOptions& options) {
    const std::string type = node.require<std::string>("type");
    const Transform T_O_S = readOptionalPose(node, "pose");
    const Transform T_W_S = T_W_O * T_O_S;
    auto positive = [&](const std::string& key, double fallback, bool required) {
      double value = fallback;
      const bool present = node.read(key, value);
      if (required && !present) fail(node.where(key), ": required key is missing");
      if (!std::isfinite(value) || value <= 0) {
        fail(node.where(key), ": must be finite and > 0, got ", value);
      }
      return value;
    };
    auto positiveVec = [&](const std::string& key) {
      Vec3 v = Vec3::Zero();
      if (!node.readVec3(key, v)) fail(node.where(key), ": required key is missing");
      if (!v.allFinite() || (v.array() <= 0).any()) {
        fail(node.where(key), ": must be finite and > 0 on every axis, got [", v.transpose(), "]");
      }
      return v;
    };
    if (type == "box") {
      scene.addMesh(id, makeBox(positiveVec("size")), T_W_S);
    } else if (type == "cylinder") {
      const double r = positive("radius", 0, true), l = positive("length", 0, true);
      int segments = 24;
      node.read("segments", segments);
      if (segments < 3 || segments > 1024) fail(node.where("segments"), ": must be in [3, 1024]");
      scene.addMesh(id, makeCylinder(r, l, segments), T_W_S);
    } else if (type == "sphere") {
      const double r = positive("radius", 0, true);
      int rings = 12;
      node.read("rings", rings);
      if (rings < 2 || rings > 512) fail(node.where("rings"), ": must be in [2, 512]");
      scene.addMesh(id, makeSphere(r, rings), T_W_S);
    } else if (type == "plane") {
      Vec2 s(0, 0);
      if (!node.readVec2("size", s)) fail(node.where("size"), ": required key is missing");
      if (!s.allFinite() || (s.array() <= 0).any())
        fail(node.where("size"), ": must be finite and > 0");
      scene.addMesh(id, makePlane(s), T_W_S);
    } else if (type == "mesh") {
      const std::string file = resolve(node.require<std::string>("file"), base_dir, options);
      const Vec3 scale = readScale(node, "scale");
      std::string fallback;  // box placeholder for missing meshes: "fallback_size"
      Vec3 fallback_size = Vec3::Zero();
      const bool has_fallback = node.readVec3("fallback_size", fallback_size);
      std::error_code ec;
      if (!fs::is_regular_file(file, ec)) {
        if (options.strict) fail(node.where("file"), ": mesh '", file, "' not found");
        if (has_fallback) {
          warn(node.where("file") + ": mesh '" + file +
               "' not found, using a box of fallback_size");
          scene.addMesh(id, makeBox(fallback_size), T_W_S);
        } else {
          warn(node.where("file") + ": mesh '" + file + "' not found, skipped");
        }
      } else {
        scene.addMesh(id, loadMeshFile(file), T_W_S, scale);
      }
    } else {
      fail(node.where("type"), " = '", type,
           "': accepted types are box, cylinder, sphere, plane, mesh");
    }
    node.finish();
  }

  void parseObject(Scene& scene, ConfigNode node, const std::string& base_dir,
                   const SceneLoadOptions& options) {
    SceneObject object;
    object.name = node.require<std::string>("name");
    std::string label;
    if (node.read("label", label)) {
      if (label.empty()) fail(node.where("label"), ": must not be empty");
      object.label = scene.labelValue(label);
    }
    std::string mode = "object";
    node.read("segmentation", mode);
    object.mode = parseSegmentationMode(mode, node.where("segmentation"));
    node.read("collision", object.collision);
    node.read("visible", object.visible);
    bool target = false;
    node.read("target", target);
    if (scene.findObject(object.name) != kNoObject) {
      fail(node.where("name"), ": duplicate object name '", object.name, "'");
    }
    const ObjectId id = scene.addObject(object);
    if (target) scene.targets.push_back(id);
    const Transform T_W_O = readOptionalPose(node, "pose");
    std::vector<ConfigNode> shapes = node.mapList("shapes");
    for (ConfigNode& shape : shapes) parseShape(scene, id, shape, T_W_O, base_dir, options);
    std::vector<ConfigNode> markers = node.mapList("markers");
    for (ConfigNode& m : markers) {
      Vec3 position = Vec3::Zero();
      if (!m.readVec3("position", position)) fail(m.where("position"), ": required key is missing");
      requireFinite(position, m, "position");
      double edge = m.require<double>("edge");
      if (!std::isfinite(edge) || edge <= 0) fail(m.where("edge"), ": must be finite and > 0 m");
      double yaw = 0;
      m.read("yaw", yaw);
      requireFinite(yaw, m, "yaw");
      m.finish();
      const Vec3 center_W = T_W_O * position;
      const double yaw_W = yaw + std::atan2(T_W_O.linear()(1, 0), T_W_O.linear()(0, 0));
      scene.addMarkerCube(id, center_W, edge, yaw_W);
    }
    if (object.label == kBackground && !markers.empty()) {
      fail(node.where("markers"), ": object '", object.name, "' has markers but no label");
    }
    if (scene.object(id).num_triangles == 0 && !shapes.empty()) {
      warn(node.where("shapes") + ": object '" + object.name + "' has no triangles");
    }
    node.finish();
  }

  Scene parse(ConfigNode root, const std::string& base_dir, const SceneLoadOptions& caller) {
    Scene scene;
    const SceneLoadOptions options = fileOptions(root, base_dir, caller);
    // 1. A generator or includes provide the base scene; this file's keys override them.
    if (auto gen = root.child("generator")) {
      const std::string type = gen->require<std::string>("type");
      std::int64_t seed = 0;
      gen->read("seed", seed);
      if (seed < 0) fail(gen->where("seed"), ": must be >= 0");
      gen->finish();
      try {
        scene = generateScene(type, static_cast<std::uint64_t>(seed));
      } catch (const Error& e) {
        fail(root.where("generator"), ": ", e.what());
      }
    }
    std::vector<std::string> includes;
    if (root.isScalar("include")) {
      includes.push_back(root.require<std::string>("include"));
    } else {
      includes = root.scalarList("include", "expected a list of file names");
    }
    for (const auto& file : includes) {
      const std::string path = resolve(file, base_dir, options);
      Scene included = loadFile(path, root.where("include"), options);
      const bool first = scene.numTriangles() == 0 && scene.objects().empty();
      if (first) {
        scene = std::move(included);
      } else {
        const std::size_t offset = scene.objects().size();
        scene.merge(included);
        for (ObjectId t : included.targets)
          scene.targets.push_back(static_cast<ObjectId>(t + offset));
        if (!scene.map_bounds.isValid()) scene.map_bounds = included.map_bounds;
        if (!scene.exploration_box.isValid()) scene.exploration_box = included.exploration_box;
      }
    }
    // 2. This file.
    std::string name;
    if (root.read("name", name)) scene.name = name;
    root.read("description", scene.description);
    for (const std::string& label : root.scalarList("labels", "expected a list of names")) {
      if (label.empty()) fail(root.where("labels"), ": expected a list of names");
      scene.labelValue(label);
    }
    if (auto box = root.child("map_bounds")) scene.map_bounds = readBox(*box);
    if (auto box = root.child("exploration_box")) scene.exploration_box = readBox(*box);
    if (auto start = root.child("start")) {
      Vec3 p = scene.start.position_W;
      start->readVec3("position", p);
      requireFinite(p, *start, "position");
      double yaw = scene.start.yaw_rad;
      start->read("yaw", yaw);
      requireFinite(yaw, *start, "yaw");
      start->finish();
      scene.start = Pose{p, yaw};
    }
    std::vector<std::string> target_objects;
    if (auto target = root.child("target")) {
      target->read("label", scene.target_label);
      target_objects = target->scalarList("objects", "expected a list of object names");
      target->finish();
      if (!scene.target_label.empty()) scene.labelValue(scene.target_label);
    }
    for (ConfigNode& object : root.mapList("objects")) {
      parseObject(scene, object, base_dir, options);
    }
    for (const auto& object_name : target_objects) {
      const ObjectId id = scene.findObject(object_name);
      if (id == kNoObject)
        fail(root.where("target.objects"), ": no object named '", object_name, "'");
      scene.targets.push_back(id);
    }
    root.finish();
    return scene;
  }

  Scene loadFile(const std::string& path, const std::string& included_from,
                 const SceneLoadOptions& options) {
    std::error_code ec;
    const std::string canonical = fs::weakly_canonical(path, ec).string();
    for (const auto& open : stack) {
      if (open == canonical) fail(included_from, ": include cycle through '", path, "'");
    }
    if (stack.size() > 16) fail(included_from, ": includes nested deeper than 16 files");
    if (!fs::is_regular_file(path, ec)) {
      fail(included_from.empty() ? path : included_from + ": '" + path + "'", ": file not found");
    }
    const std::string ext = lowerExtension(path);
    if (ext != ".yaml" && ext != ".yml") {
      // Other formats may be included too (SDF, meshes, PCD).
      return loadNonYaml(path, options, report);
    }
    stack.push_back(canonical);
    Scene scene = parse(ConfigNode::loadFile(path), fs::path(path).parent_path().string(), options);
    stack.pop_back();
    return scene;
  }
};

Scene loadYaml(const std::string& path, const SceneLoadOptions& options, SceneLoadReport* report) {
  Parser parser{report, {}};
  Scene scene = parser.loadFile(path, "", options);
  if (scene.name == "unnamed") scene.name = fs::path(path).stem().string();
  return scene;
}

/// Any supported file by extension, without binding target objects (loadSceneFile does that once
/// the whole scene, includes and all, is loaded).
Scene loadAnyFile(const std::string& path, const SceneLoadOptions& options,
                  SceneLoadReport* report) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) fail(path, ": file not found");
  const std::string ext = lowerExtension(path);
  Scene scene;
  if (ext == ".yaml" || ext == ".yml") {
    scene = loadYaml(path, options, report);
  } else {
    scene = loadNonYaml(path, options, report);
  }
  if (scene.name == "unnamed") scene.name = fs::path(path).stem().string();
  setDefaultEpisode(scene);
  if (report && scene.degenerateDropped() > 0) {
    report->warnings.push_back(path + ": " + std::to_string(scene.degenerateDropped()) +
                               " degenerate triangles dropped");
  }
  return scene;
}

Scene loadNonYaml(const std::string& path, const SceneLoadOptions& options,
                  SceneLoadReport* report) {
  const std::string ext = lowerExtension(path);
  Scene scene;
  if (ext == ".sdf" || ext == ".world") {
    scene = loadSdf(path, options, report);
  } else if (ext == ".pcd") {
    scene = loadPcdScene(path, options.pcd_voxel_m, options.pcd_label);
  } else if (ext == ".obj" || ext == ".ply" || ext == ".stl" || ext == ".dae") {
    scene.name = fs::path(path).stem().string();
    const ObjectId id = scene.addObject({scene.name});
    scene.addMesh(id, loadMeshFile(path));
  } else {
    fail(path, ": unknown scene file type '", ext,
         "' (accepted: .yaml .yml .sdf .world .pcd .obj .ply .stl .dae)");
  }
  if (scene.name == "unnamed") scene.name = fs::path(path).stem().string();
  setDefaultEpisode(scene);
  // These formats cannot state a start pose: start at the centre of the exploration box.
  if (scene.exploration_box.isValid()) scene.start.position_W = scene.exploration_box.center();
  return scene;
}

}  // namespace

Scene loadSceneYaml(const std::string& path, const SceneLoadOptions& options,
                    SceneLoadReport* report) {
  Scene scene = loadYaml(path, options, report);
  scene.bindTargetObjects();
  return scene;
}

Scene parseSceneYaml(const std::string& text, const std::string& source_name,
                     const std::string& base_dir, const SceneLoadOptions& options,
                     SceneLoadReport* report) {
  Parser parser{report, {}};
  Scene scene = parser.parse(ConfigNode::loadString(text, source_name), base_dir, options);
  scene.bindTargetObjects();
  return scene;
}

void setDefaultEpisode(Scene& scene) {
  const AlignedBox g = scene.geometryBounds();
  if (!g.isValid() && !scene.map_bounds.isValid()) return;
  if (!scene.map_bounds.isValid())
    scene.map_bounds = {g.min - Vec3::Constant(0.5), g.max + Vec3::Constant(0.5)};
  if (!scene.exploration_box.isValid()) scene.exploration_box = scene.map_bounds;
  if (scene.start.position_W.isZero() && !scene.map_bounds.contains(scene.start.position_W)) {
    scene.start.position_W = scene.exploration_box.center();
  }
}

Scene loadSceneFile(const std::string& path, const SceneLoadOptions& options,
                    SceneLoadReport* report) {
  Scene scene = loadAnyFile(path, options, report);
  scene.bindTargetObjects();
  return scene;
}

Scene loadScene(const std::string& name_or_path, const SceneLoadOptions& options,
                SceneLoadReport* report) {
  if (isBuiltinScene(name_or_path)) return builtinScene(name_or_path);
  std::error_code ec;
  if (!fs::exists(name_or_path, ec)) {
    std::string names;
    for (const auto& n : builtinSceneNames()) names += (names.empty() ? "" : ", ") + n;
    fail("scene '", name_or_path, "': neither a built-in scene (", names, ") nor an existing file");
  }
  return loadSceneFile(name_or_path, options, report);
}

}  // namespace stem::sim
