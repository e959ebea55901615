#include "stem/sim/pcd_loader.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "stem/core/error.h"

namespace stem::sim {

std::vector<Vec3> loadPcdPoints(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open PCD file");
  std::vector<std::string> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  long long width = -1, height = 1, points = -1;
  std::string data;
  std::string line;
  int line_no = 0;
  while (data.empty() && std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    auto where = [&] { return path + ": line " + std::to_string(line_no) + " (" + key + ")"; };
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      std::string f;
      while (ls >> f) fields.push_back(f);
    } else if (key == "SIZE") {
      int s;
      while (ls >> s) sizes.push_back(s);
    } else if (key == "TYPE") {
      std::string t;
      while (ls >> t) types.push_back(t.empty() ? '?' : t[0]);
    } else if (key == "COUNT") {
      int c;
      while (ls >> c) counts.push_back(c);
    } else if (key == "WIDTH") {
      if (!(ls >> width) || width < 0) fail(where(), ": expected a non-negative integer");
    } else if (key == "HEIGHT") {
      if (!(ls >> height) || height < 0) fail(where(), ": expected a non-negative integer");
    } else if (key == "POINTS") {
      if (!(ls >> points) || points < 0) fail(where(), ": expected a non-negative integer");
    } else if (key == "DATA") {
      ls >> data;
      if (data.empty()) fail(where(), ": expected ascii or binary");
    } else {
      fail(path, ": line ", line_no, ": unknown PCD header key '", key, "'");
    }
  }
  if (data.empty()) fail(path, ": PCD header has no DATA line (truncated or not a PCD file)");
  if (data == "binary_compressed")
    fail(path, ": DATA binary_compressed is not supported (use ascii or binary)");
  if (data != "ascii" && data != "binary")
    fail(path, ": DATA '", data, "': accepted values are ascii and binary");
  if (fields.empty()) fail(path, ": PCD header has no FIELDS");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      counts.size() != fields.size()) {
    fail(path, ": FIELDS, SIZE, TYPE and COUNT must have the same number of entries (",
         fields.size(), ", ", sizes.size(), ", ", types.size(), ", ", counts.size(), ")");
  }
  constexpr long long kMaxPoints = 200'000'000;
  if (points < 0 && width >= 0) {
    if (height > 0 && width > kMaxPoints / height)
      fail(path, ": WIDTH x HEIGHT = ", width, " x ", height, ": too many points (max 2e8)");
    points = width * height;
  }
  if (points < 0) fail(path, ": PCD header has neither POINTS nor WIDTH");
  if (points > kMaxPoints) fail(path, ": POINTS = ", points, ": too many (max 2e8)");
  // PCD sizes are 1, 2, 4 or 8 bytes; the values per point are bounded so that a header cannot
  // ask for gigabytes.
  long long values_per_point_total = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if ((sizes[i] != 1 && sizes[i] != 2 && sizes[i] != 4 && sizes[i] != 8) || counts[i] < 1 ||
        counts[i] > 100'000) {
      fail(path, ": field '", fields[i], "': SIZE ", sizes[i], ", COUNT ", counts[i],
           ": SIZE must be 1, 2, 4 or 8 and COUNT in [1, 100000]");
    }
    values_per_point_total += counts[i];
  }
  if (values_per_point_total > 100'000)
    fail(path, ": ", values_per_point_total, " values per point (sum of COUNT): max 100000");
  int xyz[3] = {-1, -1, -1};
  for (std::size_t i = 0; i < fields.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      if (fields[i] == std::string(1, static_cast<char>('x' + a))) xyz[a] = static_cast<int>(i);
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (xyz[a] < 0) fail(path, ": FIELDS has no '", static_cast<char>('x' + a), "'");
    const int f = xyz[a];
    if (types[f] != 'F' || (sizes[f] != 4 && sizes[f] != 8) || counts[f] != 1) {
      fail(path, ": field '", fields[f], "' must be TYPE F, SIZE 4 or 8, COUNT 1");
    }
  }
  std::vector<Vec3> out;
  out.reserve(static_cast<std::size_t>(std::min<long long>(points, 1 << 20)));  // grows as read
  if (data == "ascii") {
    std::size_t values_per_point = 0;
    for (int c : counts) values_per_point += static_cast<std::size_t>(c);
    std::vector<std::size_t> column(fields.size());
    std::size_t col = 0;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      column[i] = col;
      col += static_cast<std::size_t>(counts[i]);
    }
    std::vector<double> values(values_per_point);
    for (long long p = 0; p < points; ++p) {
      if (!std::getline(in, line)) fail(path, ": truncated: expected ", points, " points, got ", p);
      ++line_no;
      std::istringstream ls(line);
      for (std::size_t k = 0; k < values_per_point; ++k) {
        std::string token;
        if (!(ls >> token))
          fail(path, ": line ", line_no, ": expected ", values_per_point, " values");
        char* end = nullptr;
        values[k] = std::strtod(token.c_str(), &end);
        if (end == token.c_str() || *end != '\0') {
          fail(path, ": line ", line_no, ": '", token, "' is not a number");
        }
      }
      const Vec3 q(values[column[xyz[0]]], values[column[xyz[1]]], values[column[xyz[2]]]);
      if (q.allFinite()) out.push_back(q);
    }
  } else {
    std::size_t stride = 0;
    std::vector<std::size_t> offset(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      offset[i] = stride;
      stride += static_cast<std::size_t>(sizes[i]) * static_cast<std::size_t>(counts[i]);
    }
    std::vector<char> record(stride);
    for (long long p = 0; p < points; ++p) {
      if (!in.read(record.data(), static_cast<std::streamsize>(stride))) {
        fail(path, ": truncated binary data: expected ", points, " points of ", stride,
             " bytes, got ", p);
      }
      double v[3];
      for (int a = 0; a < 3; ++a) {
        const int f = xyz[a];
        if (sizes[f] == 4) {
          float x;
          std::memcpy(&x, record.data() + offset[f], 4);
          v[a] = x;
        } else {
          std::memcpy(&v[a], record.data() + offset[f], 8);
        }
      }
      const Vec3 q(v[0], v[1], v[2]);
      if (q.allFinite()) out.push_back(q);
    }
  }
  return out;
}

Scene loadPcdScene(const std::string& path, double voxel_m, const std::string& label) {
  if (!std::isfinite(voxel_m) || voxel_m <= 0)
    fail(path, ": voxel size = ", voxel_m, ": must be finite and > 0 m");
  const std::vector<Vec3> points = loadPcdPoints(path);
  if (points.empty()) fail(path, ": the point cloud has no finite points");
  std::vector<Index3> voxels;
  voxels.reserve(points.size());
  for (const Vec3& p : points) {
    const Vec3 i = (p / voxel_m).array().floor();
    if ((i.array().abs() > 1e9).any())
      fail(path, ": point [", p.transpose(), "] is too far for voxel ", voxel_m);
    voxels.push_back(i.cast<int>());
  }
  std::sort(voxels.begin(), voxels.end(), voxelLess);
  voxels.erase(std::unique(voxels.begin(), voxels.end()), voxels.end());
  Scene scene;
  scene.name = std::filesystem::path(path).stem().string();
  SceneObject object{scene.name};
  object.label = scene.labelValue(label);
  const ObjectId id = scene.addObject(object);
  // Only the faces between occupied and empty voxels: a wall of one voxel's thickness costs about
  // 4 triangles per voxel instead of a closed cube's 12, and the inside of thick walls nothing.
  scene.addMesh(id, surfaceOfVoxels(voxels, voxel_m));
  return scene;
}

}  // namespace stem::sim
