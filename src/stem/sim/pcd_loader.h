#pragma once
// PCD point clouds (PCL's format, DATA ascii or binary; binary_compressed is rejected) turned into
// occupied voxels: every voxel of edge voxel_m that holds at least one point becomes a box.

#include <string>
#include <vector>

#include "stem/core/types.h"
#include "stem/sim/scene.h"

namespace stem::sim {

/// Reads the x, y, z fields of a PCD file [m]. Throws stem::Error naming the file and the header
/// line or point on malformed, truncated or unsupported input. Non-finite points are skipped.
std::vector<Vec3> loadPcdPoints(const std::string& path);

/// One object ("<file stem>", label `label` or unlabelled) made of the occupied voxel boxes.
/// Voxel (i, j, k) spans [i, i+1) * voxel_m on each axis.
Scene loadPcdScene(const std::string& path, double voxel_m, const std::string& label = "");

}  // namespace stem::sim
