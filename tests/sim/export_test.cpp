#include "stem/sim/export.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "stem/core/error.h"
#include "stem/sim/mesh_loader.h"

namespace stem::sim {
namespace {

namespace fs = std::filesystem;

TEST(Export, ObjRoundTripThroughAssimp) {
  Scene scene;
  const ObjectId a = scene.addObject({"crate", scene.labelValue("rubble")});
  scene.addMesh(a, makeBox(Vec3(1, 2, 3)), Transform(Eigen::Translation3d(1, 0, 0)));
  const ObjectId b = scene.addObject({"post"});
  scene.addMesh(b, makeCylinder(0.2, 1.0, 6), Transform::Identity());
  const std::string path = (fs::path(::testing::TempDir()) / "stem_export_test.obj").string();
  writeObj(scene, path);
  const TriangleMesh back = loadMeshFile(path);
  EXPECT_EQ(back.size(), scene.numTriangles());
  AlignedBox box{Vec3::Constant(1e9), Vec3::Constant(-1e9)};
  for (const Vec3& v : back.vertices) {
    box.min = box.min.cwiseMin(v);
    box.max = box.max.cwiseMax(v);
  }
  EXPECT_LT((box.min - scene.geometryBounds().min).norm(), 1e-5);
  EXPECT_LT((box.max - scene.geometryBounds().max).norm(), 1e-5);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("o crate[rubble]"), std::string::npos);
  fs::remove(path);
}

TEST(Export, PngHeaderAndErrors) {
  const std::string path = (fs::path(::testing::TempDir()) / "stem_export_test.png").string();
  std::vector<std::uint8_t> pixels(7 * 5 * 3, 200);
  writePng(path, 7, 5, 3, pixels);
  std::ifstream in(path, std::ios::binary);
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                         std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 33u);
  EXPECT_EQ(bytes[1], 'P');
  EXPECT_EQ(bytes[2], 'N');
  EXPECT_EQ(bytes[3], 'G');
  EXPECT_EQ(bytes[19], 7);  // width (big endian, IHDR starts at byte 16)
  EXPECT_EQ(bytes[23], 5);  // height
  EXPECT_EQ(bytes[25], 2);  // colour type RGB
  fs::remove(path);
  EXPECT_THROW(writePng(path, 7, 5, 3, std::vector<std::uint8_t>(10)), Error);
  EXPECT_THROW(writePng("/nonexistent-dir/x.png", 7, 5, 3, pixels), Error);
  DepthImage depth(2, 1, 0.0f);
  depth.at(1, 0) = 3.5f;
  EXPECT_EQ(depthToGrey(depth, 7.0), (std::vector<std::uint8_t>{0, 128}));
}

}  // namespace
}  // namespace stem::sim
