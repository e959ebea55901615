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
  std::map<int, std::string> marker_ids;  ///< ArUco id -> label name (overrides the default)
};

LabelMap loadLabelMap(const std::string& path) {
  LabelMap map;
  if (path.empty()) return map;
  ConfigNode root = ConfigNode::loadFile(path);
  const auto rules = root.list("rules");
  for (std::size_t i = 0; i < rules.size(); ++i) {
    ConfigNode rule(rules[i], path, "rules[" + std::to_string(i) + "]");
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
      int id = -1;
      try {
        id = std::stoi(key);
      } catch (const std::exception&) {
        fail(ids->where(key), ": marker id must be an integer");
      }
      map.marker_ids[id] = ids->require<std::string>(key);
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
      const std::string rest = uri.substr(8);
      for (const auto& dir : model_dirs) {
        const fs::path candidate = fs::path(dir) / rest;
        if (fs::is_regular_file(candidate, ec)) return candidate.string();
      }
      return "";
    }
    std::string path = uri;
    if (path.rfind("file://", 0) == 0) path = path.substr(7);
    if (path.find("://") != std::string::npos) return "";  // http(s) and other schemes
    fs::path p(path);
    if (p.is_relative()) {
      if (!sdf_file.empty()) {
        p = fs::path(sdf_file).parent_path() / p;
      } else if (!model_dirs.empty()) {
        p = fs::path(model_dirs.front()) / p;
      }
    }
    if (fs::is_regular_file(p, ec)) return p.string();
    return "";
  }

  /// Label and mode for a link, from the ArUco naming rule and the mapping rules.
  std::pair<SegmentationValue, SegmentationMode> labelOf(const std::string& model_name,
                                                         const std::string& link_name,
                                                         const std::string& scoped) {
    static const std::regex aruco("aruco_visual_marker_([0-9]+)(_.*)?");
    for (const std::string* name : {&link_name, &model_name}) {
      std::smatch m;
      if (std::regex_match(*name, m, aruco)) {
        // More than 9 digits cannot be a label id (and would overflow stoi): out of the set.
        const int id = m[1].length() > 9 ? -1 : std::stoi(m[1].str());
        auto it = label_map.marker_ids.find(id);
        if (it != label_map.marker_ids.end())
          return {scene.labelValue(it->second), SegmentationMode::kObject};
        if (id >= 1 && static_cast<std::size_t>(id) <= scene.labels().size()) {
          return {static_cast<SegmentationValue>(id), SegmentationMode::kObject};
        }
        warn(source + ": ArUco marker '" + *name + "' has id " + std::to_string(id) +
             " outside the label set, left unlabelled");
        return {kBackground, SegmentationMode::kObject};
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
      const auto [label, mode] = labelOf(model->Name(), link->Name(), scoped);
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
    if (rest.rfind("model://", 0) == 0) rest = rest.substr(8);
    std::error_code ec;
    for (const auto& dir : dirs) {
      const fs::path candidate = fs::path(dir) / rest;
      if (fs::exists(candidate, ec)) return candidate.string();
    }
    return "";
  });
  sdf::Root root;
  const sdf::Errors errors = load(root, config);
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
  return loadWith(
      path, fs::path(path).parent_path().string(), options, report,
      [&](sdf::Root& root, const sdf::ParserConfig& config) { return root.Load(path, config); });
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
