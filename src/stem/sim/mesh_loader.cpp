#include "stem/sim/mesh_loader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include "stem/core/error.h"

namespace stem::sim {

namespace {

bool isPlyType(std::string_view t) {
  static constexpr std::string_view kTypes[] = {
      "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
      "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  for (std::string_view k : kTypes)
    if (t == k) return true;
  return false;
}

/// A PLY file (it starts with "ply") must have a well-formed header within its first 64 KiB:
/// "format", "comment", "obj_info", "element NAME COUNT", "property TYPE NAME", "property list
/// TYPE TYPE NAME" lines up to "end_header". assimp 5.2's PLY reader does not return on some
/// malformed headers (two 200-byte files found by the fuzzer, with a NUL in the header or a
/// property of an unknown type, kept it busy for minutes), so such a file is refused before
/// assimp sees it.
void checkPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(64 * 1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.rfind("ply", 0) != 0) return;
  std::istringstream lines(head);
  std::string line;
  std::getline(lines, line);  // "ply"
  int number = 1;
  const auto bad = [&](const std::string& why) {
    fail(path, ": PLY header line ", number, ": ", why);
  };
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "comment" || keyword == "obj_info") continue;
    for (const char c : line) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u >= 0x7f) bad("a byte that is not printable ASCII");
    }
    if (keyword == "end_header") return;
    std::vector<std::string> rest;
    for (std::string w; words >> w;) rest.push_back(w);
    if (keyword == "format") {
      if (rest.size() != 2 || (rest[0] != "ascii" && rest[0] != "binary_little_endian" &&
                               rest[0] != "binary_big_endian")) {
        bad("expected 'format ascii|binary_little_endian|binary_big_endian VERSION'");
      }
    } else if (keyword == "element") {
      if (rest.size() != 2 || rest[1].find_first_not_of("0123456789") != std::string::npos) {
        bad("expected 'element NAME COUNT'");
      }
    } else if (keyword == "property") {
      const bool scalar = rest.size() == 2 && isPlyType(rest[0]);
      const bool list =
          rest.size() == 4 && rest[0] == "list" && isPlyType(rest[1]) && isPlyType(rest[2]);
      if (!scalar && !list) bad("expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
    } else {
      bad("unknown keyword '" + keyword + "'");
    }
  }
  fail(path, ": PLY header has no end_header within its first 64 KiB");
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
