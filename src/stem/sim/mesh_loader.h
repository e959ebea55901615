#pragma once
// Mesh files through assimp: OBJ, PLY (ascii/binary), STL (ascii/binary), Collada DAE and whatever
// else assimp reads. Node transforms and Collada units are applied; Collada files are returned
// z-up as Gazebo shows them (a Y_UP file is rotated to z-up, a Z_UP file is unchanged).

#include <string>

#include "stem/sim/mesh.h"

namespace stem::sim {

/// Bounds on one import.
struct MeshImportLimits {
  /// Wall time the importer may take [s]; (0, inf).
  double time_limit_s = 60.0;
};

/// Loads every triangle of every mesh in the file into one mesh in the file's frame [file units,
/// metres by convention]. Throws stem::Error naming the file when it is missing, unreadable, has
/// no triangles, or when assimp crashes or exceeds the time limit on it: assimp runs in a child
/// process (fork), so a hostile file cannot take the caller down. Points and lines are ignored;
/// polygons are triangulated.
TriangleMesh loadMeshFile(const std::string& path, const MeshImportLimits& limits = {});

}  // namespace stem::sim
