#include "stem/sim/mesh_loader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "stem/core/error.h"

namespace stem::sim {

namespace {

/// A PLY file (it starts with "ply") must have a text header that ends with "end_header" within
/// its first 64 KiB, without control bytes: assimp 5.2's PLY reader does not return on a header
/// with NUL bytes and no end_header (a 206-byte file found by the fuzzer kept it busy for more
/// than two minutes), so such a file is refused before assimp sees it.
void checkPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(64 * 1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.rfind("ply", 0) != 0) return;
  const std::size_t end = head.find("end_header");
  if (end == std::string::npos) {
    fail(path, ": PLY header has no end_header within its first 64 KiB");
  }
  for (std::size_t i = 0; i < end; ++i) {
    const auto c = static_cast<unsigned char>(head[i]);
    if (c < 0x20 && c != '\n' && c != '\r' && c != '\t') {
      fail(path, ": PLY header has a control byte (", static_cast<int>(c), ") at offset ", i);
    }
  }
}

}  // namespace

TriangleMesh loadMeshFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) fail(path, ": mesh file not found");
  checkPlyHeader(path);
  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                  aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !scene->mRootNode) {
    fail(path, ": cannot read mesh: ", importer.GetErrorString());
  }
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  // assimp turns Collada files into y-up; Gazebo shows them z-up: rotate +90 degrees about x.
  Transform T = Transform::Identity();
  if (ext == ".dae") T.linear() = Eigen::AngleAxisd(kPi / 2, Vec3::UnitX()).toRotationMatrix();

  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const auto offset = static_cast<std::uint32_t>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      mesh.vertices.push_back(T * Vec3(p.x, p.y, p.z));
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.triangles.push_back(
          {face.mIndices[0] + offset, face.mIndices[1] + offset, face.mIndices[2] + offset});
    }
  }
  if (mesh.triangles.empty()) fail(path, ": mesh file has no triangles");
  for (const Vec3& v : mesh.vertices) {
    if (!v.allFinite()) fail(path, ": mesh has a non-finite vertex");
  }
  return mesh;
}

}  // namespace stem::sim
