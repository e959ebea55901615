#include "stem/sim/scene.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "stem/core/error.h"

namespace stem::sim {

const char* toString(SegmentationMode mode) {
  return mode == SegmentationMode::kMarker ? "marker" : "object";
}

SegmentationMode parseSegmentationMode(const std::string& text, const std::string& where) {
  if (text == "object") return SegmentationMode::kObject;
  if (text == "marker") return SegmentationMode::kMarker;
  fail(where, ": segmentation = '", text, "': accepted values are 'object' and 'marker'");
}

Scene::Scene() : labels_(LabelSet::defaults()) {}
Scene::Scene(LabelSet labels) : labels_(std::move(labels)) {}

SegmentationValue Scene::labelValue(const std::string& label) {
  if (label.empty()) return kBackground;
  if (!labels_.find(label) && labels_.size() + 1 >= std::numeric_limits<SegmentationValue>::max()) {
    fail("Scene '", name, "': more than ", labels_.size(),
         " labels (segmentation values are 16-bit)");
  }
  return static_cast<SegmentationValue>(labels_.add(label) + 1);
}

ObjectId Scene::addObject(SceneObject object) {
  if (object.name.empty()) fail("Scene '", name, "': object with an empty name");
  if (findObject(object.name) != kNoObject) {
    fail("Scene '", name, "': duplicate object name '", object.name, "'");
  }
  if (object.label > labels_.size()) {
    fail("Scene '", name, "': object '", object.name, "' has segmentation value ", object.label,
         " outside the label set (1..", labels_.size(), ")");
  }
  if (objects_.size() >= kNoObject) fail("Scene '", name, "': too many objects");
  object.num_triangles = 0;
  objects_.push_back(std::move(object));
  return static_cast<ObjectId>(objects_.size() - 1);
}

ObjectId Scene::findObject(const std::string& object_name) const {
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    if (objects_[i].name == object_name) return static_cast<ObjectId>(i);
  }
  return kNoObject;
}

void Scene::addMesh(ObjectId id, const TriangleMesh& mesh_W, bool is_marker) {
  if (id >= objects_.size()) fail("Scene '", name, "': addMesh to unknown object id ", id);
  SceneObject& obj = objects_[id];
  TriangleTag tag;
  tag.object = id;
  tag.is_marker = is_marker;
  tag.segmentation = (obj.mode == SegmentationMode::kObject || is_marker) ? obj.label : kBackground;
  for (std::size_t v = 0; v < mesh_W.vertices.size(); ++v) {
    if (!mesh_W.vertices[v].allFinite()) {
      fail("Scene '", name, "': object '", obj.name, "': vertex ", v, " is not finite");
    }
  }
  const auto offset = static_cast<std::uint32_t>(vertices_.size());
  const auto nv = mesh_W.vertices.size();
  if (nv + vertices_.size() >= std::numeric_limits<std::uint32_t>::max()) {
    fail("Scene '", name, "': too many vertices");
  }
  vertices_.reserve(vertices_.size() + nv);
  for (const Vec3& v : mesh_W.vertices) vertices_.push_back(v.cast<float>());
  for (std::size_t t = 0; t < mesh_W.triangles.size(); ++t) {
    const auto& tri = mesh_W.triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] >= nv) {
        fail("Scene '", name, "': object '", obj.name, "': triangle ", t, " references vertex ",
             tri[k], " of ", nv);
      }
    }
    // Degeneracy is judged in single precision, which is what the renderer sees.
    const Vec3 a = vertices_[offset + tri[0]].cast<double>();
    const Vec3 b = vertices_[offset + tri[1]].cast<double>();
    const Vec3 c = vertices_[offset + tri[2]].cast<double>();
    if (!(doubleArea(a, b, c) > 1e-12)) {
      ++degenerate_dropped_;
      continue;
    }
    triangles_.push_back({tri[0] + offset, tri[1] + offset, tri[2] + offset});
    tags_.push_back(tag);
    ++obj.num_triangles;
  }
}

void Scene::addMesh(ObjectId id, const TriangleMesh& mesh_M, const Transform& T_W_M,
                    const Vec3& scale, bool is_marker) {
  if (!T_W_M.matrix().allFinite() || !scale.allFinite()) {
    fail("Scene '", name, "': object '", id < objects_.size() ? objects_[id].name : "?",
         "': pose or scale is not finite");
  }
  addMesh(id, mesh_M.transformed(T_W_M, scale), is_marker);
}

void Scene::addMarkerCube(ObjectId id, const Vec3& center_W, double edge_m, double yaw_rad) {
  if (!(edge_m > 0) || !std::isfinite(edge_m)) {
    fail("Scene '", name, "': marker edge = ", edge_m, ": must be finite and > 0 m");
  }
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  T.translation() = center_W;
  addMesh(id, makeBox(Vec3::Constant(edge_m)), T, Vec3::Ones(), true);
}

AlignedBox Scene::geometryBounds() const {
  AlignedBox box;
  if (triangles_.empty()) return box;
  box.min = Vec3::Constant(std::numeric_limits<double>::infinity());
  box.max = -box.min;
  for (const auto& tri : triangles_) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 v = vertices_[tri[k]].cast<double>();
      box.min = box.min.cwiseMin(v);
      box.max = box.max.cwiseMax(v);
    }
  }
  return box;
}

void Scene::merge(const Scene& other, const std::string& name_prefix) {
  std::vector<ObjectId> remap(other.objects_.size());
  for (std::size_t i = 0; i < other.objects_.size(); ++i) {
    SceneObject obj = other.objects_[i];
    obj.name = name_prefix + obj.name;
    if (obj.label != kBackground) obj.label = labelValue(other.labels_.name(obj.label - 1));
    remap[i] = addObject(obj);
  }
  const auto offset = static_cast<std::uint32_t>(vertices_.size());
  vertices_.insert(vertices_.end(), other.vertices_.begin(), other.vertices_.end());
  for (std::size_t t = 0; t < other.triangles_.size(); ++t) {
    const auto& tri = other.triangles_[t];
    triangles_.push_back({tri[0] + offset, tri[1] + offset, tri[2] + offset});
    TriangleTag tag = other.tags_[t];
    const SceneObject& obj = objects_[remap[tag.object]];
    tag.object = remap[tag.object];
    tag.segmentation =
        (obj.mode == SegmentationMode::kObject || tag.is_marker) ? obj.label : kBackground;
    tags_.push_back(tag);
    ++objects_[tag.object].num_triangles;
  }
  degenerate_dropped_ += other.degenerate_dropped_;
}

SegmentationValue Scene::targetValue() const {
  return labels_.value(target_label).value_or(kBackground);
}

std::size_t Scene::bindTargetObjects() {
  const SegmentationValue value = targetValue();
  if (targets.empty() && value != kBackground) {
    for (std::size_t i = 0; i < objects_.size(); ++i) {
      if (objects_[i].visible && objects_[i].label == value)
        targets.push_back(static_cast<ObjectId>(i));
    }
  }
  return targets.size();
}

void Scene::validate() const {
  const std::string owner = "Scene '" + name + "'";
  if (triangles_.empty()) fail(owner, ": the scene is empty (no triangles)");
  auto checkBox = [&](const AlignedBox& box, const char* field) {
    if (!box.isValid()) {
      fail(owner, ": ", field, " = [", box.min.transpose(), "] .. [", box.max.transpose(),
           "]: must be finite with max > min on every axis");
    }
  };
  checkBox(map_bounds, "map_bounds");
  checkBox(exploration_box, "exploration_box");
  const double eps = 1e-9;
  if ((exploration_box.min.array() < map_bounds.min.array() - eps).any() ||
      (exploration_box.max.array() > map_bounds.max.array() + eps).any()) {
    fail(owner, ": exploration_box [", exploration_box.min.transpose(), "] .. [",
         exploration_box.max.transpose(), "] must lie inside map_bounds [",
         map_bounds.min.transpose(), "] .. [", map_bounds.max.transpose(), "]");
  }
  if (!start.isFinite()) fail(owner, ": start = ", start.toString(), ": must be finite");
  if (!map_bounds.contains(start.position_W)) {
    fail(owner, ": start = ", start.toString(), ": must lie inside map_bounds");
  }
  if (!target_label.empty() && !labels_.find(target_label)) {
    fail(owner, ": target_label = '", target_label, "': not in the label set");
  }
  for (ObjectId id : targets) {
    if (id >= objects_.size()) fail(owner, ": target object id ", id, " does not exist");
  }
}

std::string Scene::summary() const {
  std::ostringstream out;
  out << "scene '" << name << "'";
  if (!description.empty()) out << ": " << description;
  out << "\n  objects: " << objects_.size() << ", triangles: " << triangles_.size();
  if (degenerate_dropped_) out << " (" << degenerate_dropped_ << " degenerate dropped)";
  const AlignedBox g = geometryBounds();
  out << "\n  geometry bounds: [" << g.min.transpose() << "] .. [" << g.max.transpose() << "]";
  out << "\n  map bounds: [" << map_bounds.min.transpose() << "] .. [" << map_bounds.max.transpose()
      << "]";
  out << "\n  exploration box: [" << exploration_box.min.transpose() << "] .. ["
      << exploration_box.max.transpose() << "]";
  out << "\n  start: " << start.toString();
  out << "\n  target label: '" << target_label << "' (value " << targetValue() << "), objects:";
  for (ObjectId id : targets) out << " " << (id < objects_.size() ? objects_[id].name : "?");
  std::size_t labelled = 0;
  for (const auto& obj : objects_) labelled += obj.label != kBackground;
  out << "\n  labelled objects: " << labelled;
  return out.str();
}

}  // namespace stem::sim
