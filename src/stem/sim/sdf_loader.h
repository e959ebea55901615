#pragma once
// Gazebo SDF worlds and models through sdformat 12 (kept out of this header).
//  * geometry: box, cylinder, sphere, plane and mesh (assimp) of every link's visuals; a link's
//    collisions become a separate collision-only object "<model>::<link>/collision";
//  * poses: world pose of a visual = model pose * (nested model poses) * link pose * visual pose
//    (a `relative_to` attribute is resolved through sdformat's pose graph);
//  * URIs: model://<name>/<rest> is searched in the SDF file's directory, SceneLoadOptions::
//    search_path, then the GAZEBO_MODEL_PATH directories; file://<path> and plain paths are used as
//    they are (relative ones against the SDF file's directory). <include> elements use the same
//    search. A relative file name is made absolute (against the working directory) first;
//  * a mesh that cannot be found is reported by name and skipped, or an error with strict;
//  * labels, per link: the ArUco id of a marker, from (first found) a visual's material script
//    named ArucoVisualMarker<id>/..., the link name marker_<id>[_<k>], or a link or model named
//    aruco_visual_marker_<id>[_suffix], gives the label with segmentation value id (label index
//    id - 1, as in the original implementation) unless the mapping's `marker_ids` table names
//    another label for the id; otherwise the first rule of the mapping file
//    (SceneLoadOptions::label_map_file) whose glob pattern matches "<model>::<link>", the link
//    name or the model name.

#include <string>

#include "stem/sim/scene_loader.h"

namespace stem::sim {

/// Loads an SDF world (every model of the first world) or a model file.
Scene loadSdf(const std::string& path, const SceneLoadOptions& options = {},
              SceneLoadReport* report = nullptr);
/// Same from SDF text; `source_name` names it in messages, relative URIs resolve against base_dir.
Scene loadSdfString(const std::string& sdf_text, const std::string& source_name,
                    const std::string& base_dir, const SceneLoadOptions& options = {},
                    SceneLoadReport* report = nullptr);

/// True when `text` matches the glob `pattern` ('*' any run, '?' one character).
bool globMatch(const std::string& pattern, const std::string& text);

}  // namespace stem::sim
