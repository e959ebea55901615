#include "stem/sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stem/core/error.h"

namespace stem::sim {
namespace {

Scene boxScene() {
  Scene scene;
  scene.name = "box";
  SceneObject obj;
  obj.name = "crate";
  obj.label = scene.labelValue("rubble");
  const ObjectId id = scene.addObject(obj);
  scene.addMesh(id, makeBox(Vec3(1, 1, 1)), Transform::Identity());
  scene.map_bounds = {Vec3(-5, -5, -1), Vec3(5, 5, 3)};
  scene.exploration_box = {Vec3(-4, -4, 0), Vec3(4, 4, 2)};
  scene.start.position_W = Vec3(-3, 0, 1);
  return scene;
}

TEST(Scene, PrimitivesHaveExpectedTriangleCounts) {
  EXPECT_EQ(makeBox(Vec3(1, 2, 3)).size(), 12u);
  EXPECT_EQ(makePlane(Vec2(1, 1)).size(), 2u);
  EXPECT_EQ(makeCylinder(0.5, 2.0, 8).size(), 32u);
  const TriangleMesh sphere = makeSphere(1.0, 4);
  EXPECT_EQ(sphere.size(), 2u * 8u * (4u - 1u));
  for (const Vec3& v : sphere.vertices) EXPECT_NEAR(v.norm(), 1.0, 1e-12);
  EXPECT_THROW(makeCylinder(1, 1, 2), Error);
}

TEST(Scene, VoxelSurfaceKeepsOnlyFacesBetweenOccupiedAndEmpty) {
  // One voxel: the 6 faces of its cube.
  EXPECT_EQ(surfaceOfVoxels({Index3(0, 0, 0)}, 0.1).size(), 12u);
  // A solid 3 x 3 x 3 block: 6 x 9 outer faces, no inner ones (a cube per voxel: 27 x 12).
  std::vector<Index3> block;
  for (int x = 0; x < 3; ++x)
    for (int y = 0; y < 3; ++y)
      for (int z = 0; z < 3; ++z) block.emplace_back(x, y, z);
  const TriangleMesh mesh = surfaceOfVoxels(block, 0.5);
  ASSERT_EQ(mesh.size(), 2u * 54u);
  // Every face lies on the block's boundary and its normal points out of the block.
  const Vec3 centre = Vec3::Constant(0.75);
  for (const auto& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Vec3 normal = (b - a).cross(c - a);
    const Vec3 mid = (a + b + c) / 3.0;
    EXPECT_GT(normal.dot(mid - centre), 0.0);
    EXPECT_NEAR((mid - centre).cwiseAbs().maxCoeff(), 0.75, 1e-12);
  }
}

TEST(Scene, TagsFollowSegmentationMode) {
  Scene scene;
  SceneObject human{"human", scene.labelValue("human"), SegmentationMode::kMarker};
  const ObjectId h = scene.addObject(human);
  scene.addMesh(h, makeBox(Vec3(1, 1, 1)), Transform::Identity());
  scene.addMarkerCube(h, Vec3(0, 0, 1), 0.2);
  SceneObject dog{"dog", scene.labelValue("dog"), SegmentationMode::kObject};
  const ObjectId d = scene.addObject(dog);
  scene.addMesh(d, makeBox(Vec3(1, 1, 1)), Transform(Eigen::Translation3d(3, 0, 0)));
  ASSERT_EQ(scene.numTriangles(), 36u);
  for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(scene.tags()[i].segmentation, kBackground);
  for (std::size_t i = 12; i < 24; ++i) EXPECT_EQ(scene.tags()[i].segmentation, 1);
  for (std::size_t i = 24; i < 36; ++i) EXPECT_EQ(scene.tags()[i].segmentation, 12);
  EXPECT_EQ(scene.object(h).num_triangles, 24u);
}

TEST(Scene, DegenerateTrianglesAreDroppedAndNaNRejected) {
  Scene scene;
  const ObjectId id = scene.addObject({"thing"});
  TriangleMesh mesh;
  mesh.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(0, 1, 0)};
  mesh.triangles = {{0, 1, 2}, {0, 1, 3}};
  scene.addMesh(id, mesh);
  EXPECT_EQ(scene.numTriangles(), 1u);
  EXPECT_EQ(scene.degenerateDropped(), 1u);
  mesh.vertices[3].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(scene.addMesh(id, mesh), Error);
  mesh.vertices[3].x() = 0;
  mesh.triangles = {{0, 1, 7}};
  EXPECT_THROW(scene.addMesh(id, mesh), Error);
}

TEST(Scene, ValidateNamesTheProblem) {
  Scene ok = boxScene();
  EXPECT_NO_THROW(ok.validate());

  Scene empty;
  empty.map_bounds = ok.map_bounds;
  empty.exploration_box = ok.exploration_box;
  try {
    empty.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
  }

  Scene nan_start = boxScene();
  nan_start.start.yaw_rad = std::nan("");
  EXPECT_THROW(nan_start.validate(), Error);

  Scene outside = boxScene();
  outside.exploration_box.max.x() = 10;
  try {
    outside.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exploration_box"), std::string::npos);
  }

  Scene bad_target = boxScene();
  bad_target.target_label = "unicorn";
  EXPECT_THROW(bad_target.validate(), Error);
}

TEST(Scene, DuplicateNamesAndMergeRemapsLabels) {
  Scene a = boxScene();
  EXPECT_THROW(a.addObject({"crate"}), Error);
  Scene b(LabelSet({"blood", "rubble"}));
  SceneObject spill{"spill", b.labelValue("blood")};
  b.addMesh(b.addObject(spill), makePlane(Vec2(1, 1)));
  a.merge(b, "b/");
  const ObjectId s = a.findObject("b/spill");
  ASSERT_NE(s, kNoObject);
  EXPECT_EQ(a.object(s).label, *a.labels().value("blood"));
  EXPECT_EQ(a.tags().back().segmentation, *a.labels().value("blood"));
  EXPECT_EQ(a.numTriangles(), 14u);
}

}  // namespace
}  // namespace stem::sim
