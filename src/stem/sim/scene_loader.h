#pragma once
// Scene files. The YAML scene format (docs/scenes.md) is the native one; loadSceneFile() also
// accepts SDF worlds/models, mesh files and PCD point clouds by extension, and loadScene() accepts
// the names of the built-in scenes too.

#include <string>
#include <vector>

#include "stem/sim/scene.h"

namespace stem::sim {

struct SceneLoadOptions {
  /// Directories searched for includes, relative mesh paths and model:// URIs (after the
  /// including file's directory and its own `search_path:` directories; GAZEBO_MODEL_PATH is
  /// appended for SDF). Relative entries are relative to the working directory.
  std::vector<std::string> search_path;
  /// Missing meshes are errors (default: reported in warnings and skipped).
  bool strict = false;
  /// SDF only: YAML label mapping file (see docs/scenes.md); empty = ArUco markers only. A YAML
  /// scene's own `label_map:` replaces it for the files that scene includes.
  std::string label_map_file;
  /// PCD only: voxel edge [m] and label of the occupied voxels.
  double pcd_voxel_m = 0.1;
  std::string pcd_label;
};

/// Non-fatal findings of a load (skipped meshes, dropped degenerate triangles ...).
struct SceneLoadReport {
  std::vector<std::string> warnings;
};

/// Parses a YAML scene file (with its includes). Throws stem::Error naming the file and the key.
Scene loadSceneYaml(const std::string& path, const SceneLoadOptions& options = {},
                    SceneLoadReport* report = nullptr);
/// Parses YAML text; `source_name` names it in messages, `base_dir` resolves relative paths.
Scene parseSceneYaml(const std::string& text, const std::string& source_name,
                     const std::string& base_dir, const SceneLoadOptions& options = {},
                     SceneLoadReport* report = nullptr);

/// Every entry point below binds the target objects of the finished scene
/// (Scene::bindTargetObjects): a scene that names none gets the visible objects carrying its
/// target label.

/// Loads a file by extension: .yaml/.yml, .sdf/.world, .pcd, or a mesh (.obj .ply .stl .dae).
/// Non-YAML sources get default episode settings derived from the geometry bounds (map = bounds
/// grown by 0.5 m, exploration box = map, start at the box centre) unless the file sets them.
Scene loadSceneFile(const std::string& path, const SceneLoadOptions& options = {},
                    SceneLoadReport* report = nullptr);

/// A built-in scene name (see builtinSceneNames()) or a file path.
Scene loadScene(const std::string& name_or_path, const SceneLoadOptions& options = {},
                SceneLoadReport* report = nullptr);

/// Fills map bounds, exploration box and start from the geometry when they are unset (invalid).
void setDefaultEpisode(Scene& scene);

}  // namespace stem::sim
