#include "stem/sim/sdf_loader.h"

#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <sdf/Box.hh>
#include <sdf/Collision.hh>
#include <sdf/Cylinder.hh>
#include <sdf/Geometry.hh>
#include <sdf/Link.hh>
#include <sdf/Material.hh>
#include <sdf/Mesh.hh>
#include <sdf/Model.hh>
#include <sdf/ParserConfig.hh>
#include <sdf/Plane.hh>
#include <sdf/Root.hh>
#include <sdf/Sphere.hh>
#include <sdf/Visual.hh>
#include <sdf/World.hh>
#include <sstream>

#include "stem/core/config.h"
#include "stem/core/error.h"
#include "stem/sim/mesh_loader.h"

namespace stem::sim {

namespace fs = std::filesystem;

bool globMatch(const std::string& pattern, const std::string& text) {
  // Iterative wildcard matching with backtracking to the last '*'.
  std::size_t p = 0, t = 0, star = std::string::npos, mark = 0;
  while (t < text.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == text[t])) {
      ++p;
      ++t;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = t;
    } else if (star != std::string::npos) {
      p = star + 1;
      t = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

namespace {

struct LabelRule {
  std::string pattern;
  std::string label;
  SegmentationMode mode = SegmentationMode::kObject;
};

struct LabelMap {
  std::vector<LabelRule> rules;
  std::map<long long, std::string> marker_ids;  ///< ArUco id -> label name (overrides the default)
};

LabelMap loadLabelMap(const std::string& path) {
  LabelMap map;
  if (path.empty()) return map;
  ConfigNode root = ConfigNode::loadFile(path);
  for (ConfigNode& rule : root.mapList("rules")) {
    LabelRule r;
    r.pattern = rule.require<std::string>("pattern");
    r.label = rule.require<std::string>("label");
    std::string mode = "object";
    rule.read("segmentation", mode);
    r.mode = parseSegmentationMode(mode, rule.where("segmentation"));
    rule.finish();
    if (r.pattern.empty() || r.label.empty())
      fail(rule.where("pattern"), ": pattern and label must not be empty");
    map.rules.push_back(r);
  }
  if (auto ids = root.child("marker_ids")) {
    for (const auto& key : ids->keys()) {
      long long id = -1;
      std::size_t used = 0;
      try {
        id = std::stoll(key, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != key.size() || id < 0)
        fail(ids->where(key), ": marker id must be an integer >= 0");
      const std::string label = ids->require<std::string>(key);
      if (label.empty()) fail(ids->where(key), ": label must not be empty");
      map.marker_ids[id] = label;
    }
    ids->finish();
  }
  root.finish();
  return map;
}

Transform toTransform(const ignition::math::Pose3d& pose) {
  Transform T = Transform::Identity();
  T.translation() = Vec3(pose.Pos().X(), pose.Pos().Y(), pose.Pos().Z());
  const auto& q = pose.Rot();
  T.linear() = Quat(q.W(), q.X(), q.Y(), q.Z()).normalized().toRotationMatrix();
  return T;
}

std::vector<std::string> splitPath(const char* value) {
  std::vector<std::string> out;
  if (!value) return out;
  std::stringstream ss(value);
  std::string item;
  while (std::getline(ss, item, ':')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

/// `path` under one of `dirs`, "" when none holds it. An absolute path that does not exist (a world
/// written on another machine: /home/alice/models/human/meshes/h.dae) is looked for by its
/// trailing parts, longest first: <dir>/human/meshes/h.dae, then <dir>/meshes/h.dae, ...
std::string findUnder(const fs::path& path, const std::vector<std::string>& dirs) {
  std::error_code ec;
  if (path.is_absolute()) {
    if (fs::exists(path, ec)) return path.string();
    const std::vector<fs::path> parts(++path.begin(), path.end());  // without the root
    for (std::size_t first = 0; first < parts.size(); ++first) {
      fs::path rest;
      for (std::size_t k = first; k < parts.size(); ++k) rest /= parts[k];
      for (const auto& dir : dirs) {
        if (fs::exists(fs::path(dir) / rest, ec)) return (fs::path(dir) / rest).string();
      }
    }
    return "";
  }
  for (const auto& dir : dirs) {
    if (fs::exists(fs::path(dir) / path, ec)) return (fs::path(dir) / path).string();
  }
  return "";
}

struct SdfBuilder {
  const SceneLoadOptions& options;
  SceneLoadReport* report;
  std::string source;
  std::vector<std::string> model_dirs;
  LabelMap label_map;
  Scene scene;

  void warn(const std::string& message) {
    if (report) report->warnings.push_back(message);
  }

  /// Pose of a model, link, visual or collision in its parent's frame, honouring `relative_to`
  /// (any frame of the same scope) through sdformat's pose graph. A pose that cannot be resolved
  /// is an error naming the element.
  template <typename Element>
  Transform poseInParent(const Element* element, const std::string& where) {
    if (element->PoseRelativeTo().empty()) return toTransform(element->RawPose());
    ignition::math::Pose3d pose;
    const sdf::Errors errors = element->SemanticPose().Resolve(pose);
    if (!errors.empty()) {
      fail(source, ": ", where, ": pose relative_to '", element->PoseRelativeTo(),
           "' cannot be resolved: ", errors.front().Message());
    }
    return toTransform(pose);
  }

  /// Resolves a mesh URI; empty when not found.
  std::string resolveUri(const std::string& uri, const std::string& sdf_file) const {
    std::error_code ec;
    if (uri.rfind("model://", 0) == 0) {
      const std::string found = findUnder(fs::path(uri.substr(8)).relative_path(), model_dirs);
      return fs::is_regular_file(found, ec) ? found : "";
    }
    std::string path = uri;
    if (path.rfind("file://", 0) == 0) path = path.substr(7);
    if (path.find("://") != std::string::npos) return "";  // http(s) and other schemes
    fs::path p(path);
    if (p.is_absolute()) {
      const std::string found = findUnder(p, model_dirs);
      return fs::is_regular_file(found, ec) ? found : "";
    }
    if (!sdf_file.empty()) {
      p = fs::path(sdf_file).parent_path() / p;
    } else if (!model_dirs.empty()) {
      p = fs::path(model_dirs.front()) / p;
    }
    if (fs::is_regular_file(p, ec)) return p.string();
    return "";
  }

  /// Label of ArUco id `id` (the mapping's `marker_ids` table, else segmentation value = id);
  /// unlabelled with a warning naming `what` when the id is outside the label set.
  SegmentationValue markerLabel(long long id, const std::string& what) {
    auto it = label_map.marker_ids.find(id);
    if (it != label_map.marker_ids.end()) return scene.labelValue(it->second);
    if (id >= 1 && static_cast<std::size_t>(id) <= scene.labels().size())
      return static_cast<SegmentationValue>(id);
    warn(source + ": " + what + " has ArUco id " + std::to_string(id) +
         ", outside the label set [1, " + std::to_string(scene.labels().size()) +
         "] and absent from the label map's marker_ids: left unlabelled");
    return kBackground;
  }

  /// Label and mode for a link: the ArUco id of its markers, else the first matching mapping rule.
  /// The id comes from, in this order: a visual's material script named ArucoVisualMarker<id>/...
  /// (the texture the camera sees), the link name marker_<id>[_<k>], the link or model name
  /// aruco_visual_marker_<id>[_suffix].
  std::pair<SegmentationValue, SegmentationMode> labelOf(const std::string& model_name,
                                                         const sdf::Link& link,
                                                         const std::string& scoped) {
    static const std::regex material("ArucoVisualMarker([0-9]+)(/.*)?");
    static const std::regex marker_link("marker_([0-9]+)(_.*)?");
    static const std::regex aruco("aruco_visual_marker_([0-9]+)(_.*)?");
    // More than 9 digits cannot be a label id (and would overflow): out of the set.
    auto idOf = [](const std::smatch& m) {
      return m[1].length() > 9 ? -1LL : std::stoll(m[1].str());
    };
    std::smatch m;
    for (uint64_t v = 0; v < link.VisualCount(); ++v) {
      const sdf::Material* mat = link.VisualByIndex(v)->Material();
      if (mat == nullptr) continue;
      const std::string name = mat->ScriptName();
      if (std::regex_match(name, m, material)) {
        return {markerLabel(idOf(m), "link '" + scoped + "' (material '" + name + "')"),
                SegmentationMode::kObject};
      }
    }
    const std::string& link_name = link.Name();
    if (std::regex_match(link_name, m, marker_link))
      return {markerLabel(idOf(m), "marker link '" + scoped + "'"), SegmentationMode::kObject};
    for (const std::string* name : {&link_name, &model_name}) {
      if (std::regex_match(*name, m, aruco)) {
        return {markerLabel(idOf(m), "ArUco marker '" + *name + "'"), SegmentationMode::kObject};
      }
    }
    for (const auto& rule : label_map.rules) {
      if (globMatch(rule.pattern, scoped) || globMatch(rule.pattern, link_name) ||
          globMatch(rule.pattern, model_name)) {
        return {scene.labelValue(rule.label), rule.mode};
      }
    }
    return {kBackground, SegmentationMode::kObject};
  }

  /// Adds one geometry to `object`, placed at T_W_G.
  void addGeometry(ObjectId object, const sdf::Geometry* geom, const Transform& T_W_G,
                   const std::string& where) {
    if (!geom) return;
    switch (geom->Type()) {
      case sdf::GeometryType::BOX: {
        const auto s = geom->BoxShape()->Size();
        scene.addMesh(object, makeBox(Vec3(s.X(), s.Y(), s.Z())), T_W_G);
        break;
      }
      case sdf::GeometryType::CYLINDER: {
        const auto* c = geom->CylinderShape();
        scene.addMesh(object, makeCylinder(c->Radius(), c->Length()), T_W_G);
        break;
      }
      case sdf::GeometryType::SPHERE:
        scene.addMesh(object, makeSphere(geom->SphereShape()->Radius()), T_W_G);
        break;
      case sdf::GeometryType::PLANE: {
        const auto* p = geom->PlaneShape();
        const Vec3 n(p->Normal().X(), p->Normal().Y(), p->Normal().Z());
        Transform T = Transform::Identity();
        if (n.norm() > 0)
          T.linear() = Quat::FromTwoVectors(Vec3::UnitZ(), n.normalized()).toRotationMatrix();
        scene.addMesh(object, makePlane(Vec2(p->Size().X(), p->Size().Y())), T_W_G * T);
        break;
      }
      case sdf::GeometryType::MESH: {
        const auto* m = geom->MeshShape();
        const std::string file = resolveUri(m->Uri(), m->FilePath());
        if (file.empty()) {
          if (options.strict) fail(source, ": ", where, ": mesh '", m->Uri(), "' not found");
          warn(source + ": " + where + ": mesh '" + m->Uri() + "' not found, skipped");
          return;
        }
        const auto s = m->Scale();
        try {
          scene.addMesh(object, loadMeshFile(file), T_W_G, Vec3(s.X(), s.Y(), s.Z()));
        } catch (const Error& e) {
          if (options.strict) fail(source, ": ", where, ": ", e.what());
          warn(source + ": " + where + ": " + e.what() + ", skipped");
        }
        break;
      }
      default:
        warn(source + ": " + where + ": unsupported geometry type " +
             std::to_string(static_cast<int>(geom->Type())) + ", skipped");
    }
  }

  void addModel(const sdf::Model* model, const Transform& T_W_parent, const std::string& prefix) {
    const std::string model_name = prefix + model->Name();
    const Transform T_W_M = T_W_parent * poseInParent(model, "model '" + model_name + "'");
    for (uint64_t l = 0; l < model->LinkCount(); ++l) {
      const sdf::Link* link = model->LinkByIndex(l);
      const std::string scoped = model_name + "::" + link->Name();
      const Transform T_W_L = T_W_M * poseInParent(link, "link '" + scoped + "'");
      const auto [label, mode] = labelOf(model->Name(), *link, scoped);
      const bool has_collisions = link->CollisionCount() > 0;
      if (link->VisualCount() > 0) {
        SceneObject obj{scoped, label, mode};
        obj.collision = !has_collisions;
        const ObjectId id = scene.addObject(obj);
        for (uint64_t v = 0; v < link->VisualCount(); ++v) {
          const sdf::Visual* visual = link->VisualByIndex(v);
          const std::string where = scoped + " visual '" + visual->Name() + "'";
          addGeometry(id, visual->Geom(), T_W_L * poseInParent(visual, where), where);
        }
      }
      if (has_collisions) {
        SceneObject obj{scoped + "/collision", label, mode};
        obj.visible = link->VisualCount() == 0;
        const ObjectId id = scene.addObject(obj);
        for (uint64_t c = 0; c < link->CollisionCount(); ++c) {
          const sdf::Collision* collision = link->CollisionByIndex(c);
          const std::string where = scoped + " collision '" + collision->Name() + "'";
          addGeometry(id, collision->Geom(), T_W_L * poseInParent(collision, where), where);
        }
      }
    }
    for (uint64_t m = 0; m < model->ModelCount(); ++m) {
      addModel(model->ModelByIndex(m), T_W_M, model_name + "::");
    }
  }
};

Scene loadWith(const std::string& source, const std::string& base_dir,
               const SceneLoadOptions& options, SceneLoadReport* report,
               const std::function<sdf::Errors(sdf::Root&, const sdf::ParserConfig&)>& load) {
  SdfBuilder builder{options, report, source, {}, loadLabelMap(options.label_map_file), Scene()};
  if (!base_dir.empty()) builder.model_dirs.push_back(base_dir);
  for (const auto& dir : options.search_path) builder.model_dirs.push_back(dir);
  for (const auto& dir : splitPath(std::getenv("GAZEBO_MODEL_PATH")))
    builder.model_dirs.push_back(dir);

  sdf::ParserConfig config;
  const std::vector<std::string> dirs = builder.model_dirs;
  config.SetFindCallback([dirs](const std::string& uri) -> std::string {
    std::string rest = uri;
    if (rest.rfind("model://", 0) == 0) {
      rest = fs::path(rest.substr(8)).relative_path().string();
    } else if (rest.rfind("file://", 0) == 0) {
      rest = rest.substr(7);
    }
    return findUnder(rest, dirs);
  });
  sdf::Root root;
  sdf::Errors errors;
  try {
    errors = load(root, config);
  } catch (const std::exception& e) {
    // sdformat 12 itself throws on some malformed input (std::stoi of a non-numeric version
    // attribute: a fuzzer finding), instead of reporting an sdf::Error.
    fail(source, ": SDF error: sdformat failed (", e.what(), ")");
  }
  if (!errors.empty()) {
    std::ostringstream message;
    message << source << ": SDF error";
    for (std::size_t i = 0; i < errors.size() && i < 5; ++i)
      message << (i ? "; " : ": ") << errors[i].Message();
    throw Error(message.str());
  }
  if (root.WorldCount() > 0) {
    const sdf::World* world = root.WorldByIndex(0);
    builder.scene.name = world->Name();
    for (uint64_t m = 0; m < world->ModelCount(); ++m) {
      builder.addModel(world->ModelByIndex(m), Transform::Identity(), "");
    }
  } else if (root.Model()) {
    builder.scene.name = root.Model()->Name();
    builder.addModel(root.Model(), Transform::Identity(), "");
  } else {
    fail(source, ": SDF has neither a <world> nor a <model>");
  }
  if (builder.scene.numTriangles() == 0) fail(source, ": SDF produced no triangles (empty scene)");
  return std::move(builder.scene);
}

}  // namespace

Scene loadSdf(const std::string& path, const SceneLoadOptions& options, SceneLoadReport* report) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) fail(path, ": SDF file not found");
  // sdformat resolves a relative file name through its own search (SDF_PATH, the find callback),
  // not against the working directory: hand it the absolute path. Messages keep `path`.
  fs::path absolute = fs::absolute(path, ec);
  if (ec) fail(path, ": cannot make the path absolute: ", ec.message());
  absolute = absolute.lexically_normal();
  return loadWith(path, absolute.parent_path().string(), options, report,
                  [&](sdf::Root& root, const sdf::ParserConfig& config) {
                    return root.Load(absolute.string(), config);
                  });
}

Scene loadSdfString(const std::string& sdf_text, const std::string& source_name,
                    const std::string& base_dir, const SceneLoadOptions& options,
                    SceneLoadReport* report) {
  return loadWith(source_name, base_dir, options, report,
                  [&](sdf::Root& root, const sdf::ParserConfig& config) {
                    return root.LoadSdfString(sdf_text, config);
                  });
}

}  // namespace stem::sim
