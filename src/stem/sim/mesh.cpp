#include "stem/sim/mesh.h"

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"

namespace stem::sim {

namespace {

template <typename T>
void reserveGrowing(std::vector<T>& v, std::size_t needed) {
  if (v.capacity() < needed) v.reserve(std::max(needed, 2 * v.capacity()));
}

}  // namespace

void TriangleMesh::append(const TriangleMesh& other, const Transform& T_this_other) {
  const auto offset = static_cast<std::uint32_t>(vertices.size());
  // Geometric growth: an exact reserve per call would copy the whole mesh on every append
  // (quadratic in the number of appends, e.g. one box per occupied voxel of a point-cloud map).
  reserveGrowing(vertices, vertices.size() + other.vertices.size());
  for (const Vec3& v : other.vertices) vertices.push_back(T_this_other * v);
  reserveGrowing(triangles, triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles)
    triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

TriangleMesh TriangleMesh::transformed(const Transform& T, const Vec3& scale) const {
  TriangleMesh out;
  out.triangles = triangles;
  out.vertices.reserve(vertices.size());
  for (const Vec3& v : vertices) out.vertices.push_back(T * Vec3(v.cwiseProduct(scale)));
  // A negative scale mirrors the mesh; keep the winding outward.
  if (scale.x() * scale.y() * scale.z() < 0) {
    for (auto& t : out.triangles) std::swap(t[1], t[2]);
  }
  return out;
}

void appendVoxelFace(TriangleMesh& mesh, const Vec3& lo, double edge_m, int axis, int side,
                     FaceNormal normal) {
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  Vec3 base = lo;
  base[axis] += side ? edge_m : 0.0;
  Vec3 du = Vec3::Zero(), dv = Vec3::Zero();
  du[u] = edge_m;
  dv[v] = edge_m;
  const auto o = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.push_back(base);
  mesh.vertices.push_back(base + du);
  mesh.vertices.push_back(base + du + dv);
  mesh.vertices.push_back(base + dv);
  // du x dv = +axis. Into the voxel: -axis on the high side, +axis on the low side.
  const bool minus_axis = (side == 1) == (normal == FaceNormal::kIntoVoxel);
  if (minus_axis) {
    mesh.triangles.push_back({o, o + 2, o + 1});
    mesh.triangles.push_back({o, o + 3, o + 2});
  } else {
    mesh.triangles.push_back({o, o + 1, o + 2});
    mesh.triangles.push_back({o, o + 2, o + 3});
  }
}

bool voxelLess(const Index3& a, const Index3& b) {
  return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
}

TriangleMesh surfaceOfVoxels(const std::vector<Index3>& voxels, double voxel_m) {
  const auto occupied = [&](const Index3& i) {
    return std::binary_search(voxels.begin(), voxels.end(), i, voxelLess);
  };
  TriangleMesh mesh;
  for (const Index3& i : voxels) {
    const Vec3 lo = i.cast<double>() * voxel_m;
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        Index3 n = i;
        n[axis] += side ? 1 : -1;
        if (!occupied(n)) appendVoxelFace(mesh, lo, voxel_m, axis, side, FaceNormal::kOutOfVoxel);
      }
    }
  }
  return mesh;
}

TriangleMesh makeBox(const Vec3& size_m) {
  const Vec3 h = 0.5 * size_m;
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                               (i & 4) ? h.z() : -h.z());
  }
  // Two triangles per face, outward normals.
  mesh.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},   // -z, +z
                    {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},   // -y, +y
                    {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};  // -x, +x
  return mesh;
}

TriangleMesh makeCylinder(double radius_m, double length_m, int segments) {
  if (segments < 3) fail("makeCylinder: segments = ", segments, ": must be >= 3");
  TriangleMesh mesh;
  const double hz = 0.5 * length_m;
  mesh.vertices.emplace_back(0, 0, -hz);  // 0: bottom centre
  mesh.vertices.emplace_back(0, 0, hz);   // 1: top centre
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * kPi * i / segments;
    mesh.vertices.emplace_back(radius_m * std::cos(a), radius_m * std::sin(a), -hz);
    mesh.vertices.emplace_back(radius_m * std::cos(a), radius_m * std::sin(a), hz);
  }
  for (int i = 0; i < segments; ++i) {
    const auto b0 = static_cast<std::uint32_t>(2 + 2 * i), t0 = b0 + 1;
    const auto b1 = static_cast<std::uint32_t>(2 + 2 * ((i + 1) % segments)), t1 = b1 + 1;
    mesh.triangles.push_back({0, b1, b0});
    mesh.triangles.push_back({1, t0, t1});
    mesh.triangles.push_back({b0, b1, t0});
    mesh.triangles.push_back({t0, b1, t1});
  }
  return mesh;
}

TriangleMesh makeSphere(double radius_m, int rings) {
  if (rings < 2) fail("makeSphere: rings = ", rings, ": must be >= 2");
  const int slices = 2 * rings;
  TriangleMesh mesh;
  for (int r = 0; r <= rings; ++r) {
    const double polar = kPi * r / rings;
    for (int s = 0; s < slices; ++s) {
      const double az = 2.0 * kPi * s / slices;
      mesh.vertices.emplace_back(radius_m * std::sin(polar) * std::cos(az),
                                 radius_m * std::sin(polar) * std::sin(az),
                                 radius_m * std::cos(polar));
    }
  }
  auto id = [slices](int r, int s) {
    return static_cast<std::uint32_t>(r * slices + (s % slices));
  };
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < slices; ++s) {
      if (r > 0) mesh.triangles.push_back({id(r, s), id(r + 1, s), id(r, s + 1)});
      if (r + 1 < rings) mesh.triangles.push_back({id(r, s + 1), id(r + 1, s), id(r + 1, s + 1)});
    }
  }
  return mesh;
}

TriangleMesh makePlane(const Vec2& size_m) {
  const double hx = 0.5 * size_m.x(), hy = 0.5 * size_m.y();
  TriangleMesh mesh;
  mesh.vertices = {Vec3(-hx, -hy, 0), Vec3(hx, -hy, 0), Vec3(hx, hy, 0), Vec3(-hx, hy, 0)};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

double doubleArea(const Vec3& a, const Vec3& b, const Vec3& c) {
  return (b - a).cross(c - a).norm();
}

}  // namespace stem::sim
