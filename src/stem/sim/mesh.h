#pragma once
// Indexed triangle meshes and the primitive shapes of the scene format. Coordinates are metres in
// the mesh's own frame M; a mesh is placed in the world with a transform T_W_M.

#include <array>
#include <cstdint>
#include <vector>

#include "stem/core/types.h"

namespace stem::sim {

/// Indexed triangle mesh owned by value. Triangles are counter-clockwise seen from outside for the
/// closed primitives; the renderer does not cull back faces, so orientation only matters for
/// export.
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  std::size_t size() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }
  /// Appends `other` mapped through T_this_other.
  void append(const TriangleMesh& other, const Transform& T_this_other = Transform::Identity());
  /// Returns a copy with every vertex mapped through T (scale applied first when given).
  TriangleMesh transformed(const Transform& T, const Vec3& scale = Vec3::Ones()) const;
};

/// Axis-aligned box centred at the origin with edge lengths `size_m` (12 triangles).
TriangleMesh makeBox(const Vec3& size_m);
/// Closed cylinder along +z centred at the origin (as in SDF): radius, total length, `segments`
/// facets around the axis (>= 3).
TriangleMesh makeCylinder(double radius_m, double length_m, int segments = 24);
/// UV sphere centred at the origin with `rings` latitude bands (>= 2) and 2 * rings longitudes.
TriangleMesh makeSphere(double radius_m, int rings = 12);
/// Rectangle in the z = 0 plane centred at the origin, normal +z, extent `size_m` (x, y).
TriangleMesh makePlane(const Vec2& size_m);

/// Which way a voxel face's normal points (voxel faces of surfaceOfVoxels-style meshes).
enum class FaceNormal : std::uint8_t {
  kIntoVoxel,   ///< into the voxel whose face it is (its neighbour is solid: a carved cavity)
  kOutOfVoxel,  ///< out of the voxel into its neighbour (the voxel is solid: an occupied set)
};
/// Appends the face of the voxel [lo, lo + edge_m]^3 on its `side` (0 = low, 1 = high) along
/// `axis` (0, 1, 2 = x, y, z) as two triangles.
void appendVoxelFace(TriangleMesh& mesh, const Vec3& lo, double edge_m, int axis, int side,
                     FaceNormal normal);

/// The surface of a set of occupied voxels of edge voxel_m (voxel i spans [i, i + 1) * voxel_m):
/// only the faces between an occupied and an empty voxel, two triangles each, normals out of the
/// occupied voxels. `voxels` must be sorted (lexicographic x, y, z) and unique. Linear in the
/// number of voxels times log of it (the neighbour lookups).
TriangleMesh surfaceOfVoxels(const std::vector<Index3>& voxels, double voxel_m);
/// The order surfaceOfVoxels expects: lexicographic in x, then y, then z.
bool voxelLess(const Index3& a, const Index3& b);

/// Twice the area of a triangle [m^2]; 0 for degenerate ones.
double doubleArea(const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace stem::sim
