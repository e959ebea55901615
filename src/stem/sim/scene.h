#pragma once
// The simulator's ground truth: a triangle soup where every triangle carries the id of the object
// it belongs to and the segmentation value it shows to the semantic camera, plus the episode set-up
// (map bounds, exploration box, start pose, target). All coordinates are in the world frame W
// (z up, metres). Every scene source (YAML, meshes, SDF, PCD, built-in generators) produces this.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "stem/core/grid.h"
#include "stem/core/labels.h"
#include "stem/core/pose.h"
#include "stem/sim/mesh.h"

namespace stem::sim {

using ObjectId = std::uint32_t;
/// Id used by the renderer for "no object hit".
inline constexpr ObjectId kNoObject = 0xFFFFFFFFu;

/// How an object's semantic label reaches the segmentation image.
enum class SegmentationMode {
  kObject,  ///< every triangle of the object shows its label
  kMarker,  ///< only the object's marker patches/cubes show the label (the paper's ArUco proxy);
            ///< the object's own surface renders as background (0)
};
const char* toString(SegmentationMode mode);
/// Parses "object" / "marker"; throws stem::Error naming `where` otherwise.
SegmentationMode parseSegmentationMode(const std::string& text, const std::string& where);

/// One named object of the scene. Its triangles live in the scene's flat arrays.
struct SceneObject {
  std::string name;                       ///< unique within the scene
  SegmentationValue label = kBackground;  ///< label index + 1 in Scene::labels(); 0 = unlabelled
  SegmentationMode mode = SegmentationMode::kObject;
  bool collision = true;          ///< counts for vehicle collisions (visual-only objects set false)
  bool visible = true;            ///< seen by the camera (collision-only objects set false)
  std::size_t num_triangles = 0;  ///< triangles added to this object so far (set by Scene)
};

/// Per-triangle tags, parallel to Scene::triangles().
struct TriangleTag {
  ObjectId object = 0;
  SegmentationValue segmentation = kBackground;  ///< what the camera sees on this triangle
  bool is_marker = false;
};

/// A scene under construction or finished. Not thread-safe for writing; read-only use (renderer,
/// collision checks) is safe from many threads.
class Scene {
 public:
  /// Empty scene with the 23 default labels.
  Scene();
  explicit Scene(LabelSet labels);

  // ---- labels and objects ----
  const LabelSet& labels() const { return labels_; }
  /// Segmentation value of `label`; adds the label to the set if it is new.
  SegmentationValue labelValue(const std::string& label);
  /// Adds an object; throws stem::Error on an empty or duplicate name or an out-of-set label.
  ObjectId addObject(SceneObject object);
  const std::vector<SceneObject>& objects() const { return objects_; }
  const SceneObject& object(ObjectId id) const { return objects_.at(id); }
  /// Object id by name, kNoObject when absent.
  ObjectId findObject(const std::string& name) const;

  // ---- geometry ----
  /// Adds the mesh (in W) to `object`. Triangles with non-finite vertices throw stem::Error naming
  /// the object; degenerate (zero-area) triangles are dropped and counted in degenerateDropped().
  /// `is_marker` tags marker patches: they show the object's label in both segmentation modes.
  void addMesh(ObjectId object, const TriangleMesh& mesh_W, bool is_marker = false);
  /// Convenience: mesh in its own frame, placed with T_W_M and scaled (per axis) before placing.
  void addMesh(ObjectId object, const TriangleMesh& mesh_M, const Transform& T_W_M,
               const Vec3& scale = Vec3::Ones(), bool is_marker = false);
  /// Adds a marker cube of edge `edge_m` centred at `center_W` (axis-aligned, yaw about z) to
  /// `object`: the ArUco proxy of the original worlds.
  void addMarkerCube(ObjectId object, const Vec3& center_W, double edge_m, double yaw_rad = 0.0);

  std::size_t numTriangles() const { return tags_.size(); }
  std::size_t numVertices() const { return vertices_.size(); }
  /// Vertex positions in W, single precision (the renderer's format).
  const std::vector<Vec3f>& vertices() const { return vertices_; }
  const std::vector<std::array<std::uint32_t, 3>>& triangles() const { return triangles_; }
  const std::vector<TriangleTag>& tags() const { return tags_; }
  /// Triangle corner k (0..2) of triangle i in W.
  Vec3 corner(std::size_t i, int k) const { return vertices_[triangles_[i][k]].cast<double>(); }
  std::size_t degenerateDropped() const { return degenerate_dropped_; }
  /// Bounding box of all triangles (invalid box when the scene is empty).
  AlignedBox geometryBounds() const;
  /// Appends every object and triangle of `other` (object names must stay unique; labels are
  /// re-mapped by name). Episode settings of `other` are ignored.
  void merge(const Scene& other, const std::string& name_prefix = "");

  // ---- episode set-up ----
  std::string name = "unnamed";
  std::string description;
  /// Extent of the planner's map [m] (the original: map origin and size).
  AlignedBox map_bounds;
  /// Box the planner must explore; inside map_bounds.
  AlignedBox exploration_box;
  /// Start pose of the body frame.
  Pose start;
  /// Target label searched for (e.g. "human"); its segmentation value is targetValue().
  std::string target_label = "human";
  /// Objects that are the target (for reporting and occlusion checks); may be empty only for
  /// exploration-only scenes.
  std::vector<ObjectId> targets;

  /// Segmentation value of target_label (0 when the label is not in the set).
  SegmentationValue targetValue() const;
  /// When `targets` is empty, makes every visible object labelled target_label a target object
  /// (whichever source set the label: YAML, an SDF label map, an ArUco marker name). Explicit
  /// targets are kept as they are. Returns the number of target objects afterwards.
  std::size_t bindTargetObjects();
  /// Throws stem::Error naming the scene and the field when the scene cannot run an episode:
  /// no triangles, invalid or non-finite boxes, box outside the map, start pose non-finite or
  /// outside the box, unknown target label or target object ids.
  void validate() const;
  /// One-paragraph summary (objects, triangles, boxes, start, target).
  std::string summary() const;

 private:
  LabelSet labels_;
  std::vector<SceneObject> objects_;
  std::vector<Vec3f> vertices_;
  std::vector<std::array<std::uint32_t, 3>> triangles_;
  std::vector<TriangleTag> tags_;
  std::size_t degenerate_dropped_ = 0;
};

}  // namespace stem::sim
