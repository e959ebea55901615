#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "stem/core/error.h"
#include "stem/sim/mesh_loader.h"
#include "stem/sim/pcd_loader.h"
#include "stem/sim/scene_loader.h"
#include "stem/sim/sdf_loader.h"

namespace stem::sim {
namespace {

namespace fs = std::filesystem;

class Loaders : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("stem_sim_loaders_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  /// Expects a stem::Error whose message contains every fragment.
  template <typename F>
  void expectError(F f, std::initializer_list<const char*> fragments) {
    try {
      f();
      ADD_FAILURE() << "no error thrown";
    } catch (const Error& e) {
      for (const char* fragment : fragments) {
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
            << "message '" << e.what() << "' lacks '" << fragment << "'";
      }
    }
  }
  fs::path dir_;
};

const char* kObj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
const char* kPly =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float "
    "z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 "
    "1 2\n";
const char* kStl =
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 2 0 0\nvertex 0 2 0\nendloop\n"
    "endfacet\nendsolid t\n";

std::string dae(const char* up_axis, const char* positions) {
  return std::string(R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>)") +
         up_axis + R"(</up_axis></asset>
  <library_geometries><geometry id="tri" name="tri"><mesh>
    <source id="tri-pos"><float_array id="tri-pos-array" count="9">)" +
         positions + R"(</float_array>
      <technique_common><accessor source="#tri-pos-array" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="tri-vtx"><input semantic="POSITION" source="#tri-pos"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#tri-vtx" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="Scene"><node id="n"><instance_geometry url="#tri"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#Scene"/></scene>
</COLLADA>
)";
}

TEST_F(Loaders, MeshFormats) {
  const TriangleMesh obj = loadMeshFile(write("quad.obj", kObj));
  EXPECT_EQ(obj.size(), 2u);
  const TriangleMesh ply = loadMeshFile(write("tri.ply", kPly));
  ASSERT_EQ(ply.size(), 1u);
  const TriangleMesh stl = loadMeshFile(write("tri.stl", kStl));
  ASSERT_EQ(stl.size(), 1u);
  double max_x = 0;
  for (const Vec3& v : stl.vertices) max_x = std::max(max_x, v.x());
  EXPECT_DOUBLE_EQ(max_x, 2.0);
  // Binary STL: 80-byte header, count, one 50-byte facet.
  std::string bin(80, '\0');
  const std::uint32_t count = 1;
  bin.append(reinterpret_cast<const char*>(&count), 4);
  const float facet[12] = {0, 0, 1, 0, 0, 0, 3, 0, 0, 0, 3, 0};
  bin.append(reinterpret_cast<const char*>(facet), sizeof(facet));
  bin.append(2, '\0');
  EXPECT_EQ(loadMeshFile(write("bin.stl", bin)).size(), 1u);
  // Collada: a Z_UP file keeps z; a Y_UP file is turned z-up as Gazebo shows it.
  const TriangleMesh zup = loadMeshFile(write("zup.dae", dae("Z_UP", "0 0 1  1 0 1  0 1 1")));
  ASSERT_EQ(zup.size(), 1u);
  for (const Vec3& v : zup.vertices) EXPECT_NEAR(v.z(), 1.0, 1e-6);
  const TriangleMesh yup = loadMeshFile(write("yup.dae", dae("Y_UP", "0 1 0  1 1 0  0 1 1")));
  for (const Vec3& v : yup.vertices) EXPECT_NEAR(v.z(), 1.0, 1e-6);
}

TEST_F(Loaders, MeshErrors) {
  expectError([&] { loadMeshFile((dir_ / "absent.obj").string()); }, {"absent.obj", "not found"});
  expectError([&] { loadMeshFile(write("garbage.ply", "ply\nthis is not a ply file\n")); },
              {"garbage.ply"});
  expectError([&] { loadMeshFile(write("empty.obj", "v 0 0 0\n")); }, {"empty.obj"});
  // assimp hangs on some malformed PLY headers (fuzzer findings: a NUL byte, an unknown type):
  // refused before assimp reads it.
  const std::string nul_header("ply\nformat ascii 1.0\nelement vertex 3\nend\0\0_header\n", 51);
  expectError([&] { loadMeshFile(write("nul.ply", nul_header)); }, {"nul.ply", "line 4"});
  const std::string bad_type(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty t x\nend_header\n0 0 0\n");
  expectError([&] { loadMeshFile(write("type.ply", bad_type)); }, {"type.ply", "line 4"});
  expectError([&] { loadMeshFile(write("open.ply", "ply\nformat ascii 1.0\n")); },
              {"open.ply", "end_header"});
  expectError([&] { loadMeshFile(write("ok.obj", kObj), MeshImportLimits{0.0}); },
              {"time_limit_s", "> 0"});
  // The import runs in a child process with a deadline; a limit that has passed before the first
  // byte arrives fails with the file's name, and the child is killed and reaped.
  expectError([&] { loadMeshFile(write("slow.obj", kObj), MeshImportLimits{1e-9}); },
              {"slow.obj", "did not finish"});
}

// A malformed Collada file on which assimp 5.2.5 dereferences a null pointer (a fuzzer finding,
// docs/robustness.md): the crash is the child's, the caller gets a stem::Error naming the file.
TEST_F(Loaders, MeshImporterCrashIsAnError) {
  std::ifstream in(
      std::string(STEM_SOURCE_DIR) + "/tests/fuzz/corpus/mesh/regression-assimp-collada-segv.bin",
      std::ios::binary);
  ASSERT_TRUE(in) << "regression input missing";
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(static_cast<unsigned char>(bytes.at(0)) % 4, 3u) << "the fuzz input picks .dae";
  const std::string path = write("crash.dae", bytes.substr(1));
  expectError([&] { loadMeshFile(path); }, {"crash.dae", "mesh importer (assimp)", "crashed"});
  // The process that asked is unharmed: the next import works.
  EXPECT_EQ(loadMeshFile(write("after.obj", kObj)).size(), 2u);
}

TEST_F(Loaders, YamlSceneWithPrimitivesMeshesMarkersAndIncludes) {
  write("meshes/quad.obj", kObj);
  write("base.yaml", R"(
labels: [drone]
objects:
  - name: floor
    label: ground
    shapes: [{type: plane, size: [10, 10]}]
)");
  const std::string path = write("scene.yaml", R"(
name: test
include: [base.yaml]
map_bounds: {min: [-5, -5, -1], max: [5, 5, 3]}
exploration_box: {min: [-4, -4, 0], max: [4, 4, 2]}
start: {position: [-3, 0, 1], yaw: 0.5}
target: {label: human, objects: [person]}
objects:
  - name: person
    label: human
    segmentation: marker
    pose: {position: [2, 0, 0], yaw: 1.5707963267948966}
    shapes:
      - {type: box, size: [0.4, 1.2, 0.3], pose: {position: [0, 0, 0.15]}}
      - {type: sphere, radius: 0.1, rings: 4, pose: {position: [0, 0.7, 0.1]}}
    markers:
      - {position: [1, 0, 0.5], edge: 0.2}
  - name: post
    shapes:
      - {type: cylinder, radius: 0.1, length: 2, segments: 8, pose: {position: [0, 3, 1], rpy: [0, 0, 0]}}
  - name: sculpture
    label: drone
    collision: false
    shapes:
      - {type: mesh, file: meshes/quad.obj, scale: [2, 2, 1]}
      - {type: mesh, file: meshes/missing.obj, fallback_size: [1, 1, 1]}
)");
  SceneLoadReport report;
  const Scene s = loadSceneYaml(path, {}, &report);
  EXPECT_EQ(s.name, "test");
  EXPECT_NO_THROW(s.validate());
  EXPECT_NEAR(s.start.yaw_rad, 0.5, 1e-12);
  ASSERT_EQ(s.targets.size(), 1u);
  EXPECT_EQ(s.object(s.targets[0]).name, "person");
  EXPECT_TRUE(s.labels().find("drone"));
  const ObjectId person = s.findObject("person");
  EXPECT_EQ(s.object(person).mode, SegmentationMode::kMarker);
  EXPECT_EQ(s.object(person).num_triangles, 12u + 2u * 8u * 3u + 12u);
  EXPECT_EQ(s.object(s.findObject("post")).num_triangles, 32u);
  EXPECT_EQ(s.object(s.findObject("sculpture")).num_triangles, 2u + 12u);  // mesh + fallback box
  EXPECT_FALSE(s.object(s.findObject("sculpture")).collision);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("missing.obj"), std::string::npos);
  // Marker in the object frame: (1, 0, 0.5) rotated by yaw 90 degrees around (2, 0, 0) -> (2, 1,
  // 0.5).
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < s.numTriangles(); ++i) {
    if (s.tags()[i].is_marker) sum += s.corner(i, 0) + s.corner(i, 1) + s.corner(i, 2);
  }
  EXPECT_LT((sum / 36.0 - Vec3(2, 1, 0.5)).norm(), 1e-6);
  // Mesh scale: the 1 x 1 quad scaled by 2 spans 2 m.
  const AlignedBox g = s.geometryBounds();
  EXPECT_NEAR(g.max.x(), 5.0, 1e-6);  // the included floor plane
  // Strict mode turns the missing mesh into an error naming file and key.
  SceneLoadOptions strict;
  strict.strict = true;
  expectError([&] { loadSceneYaml(path, strict); },
              {"scene.yaml", "objects[2].shapes[1].file", "missing.obj"});
}

TEST_F(Loaders, YamlErrorsNameFileAndKey) {
  auto load = [&](const std::string& text) { return loadSceneYaml(write("bad.yaml", text)); };
  expectError([&] { load("objects:\n  - name: a\n    colour: red\n"); },
              {"bad.yaml", "objects[0].colour"});
  expectError([&] { load("mapbounds: {min: [0, 0, 0], max: [1, 1, 1]}\n"); },
              {"bad.yaml", "mapbounds"});
  expectError([&] { load("objects:\n  - name: a\n    pose: {position: [0, .nan, 0]}\n"); },
              {"bad.yaml", "objects[0].pose.position", "finite"});
  expectError([&] { load("objects:\n  - name: a\n    pose: {position: [0, 0]}\n"); },
              {"objects[0].pose.position"});
  expectError([&] { load("objects:\n  - name: a\n    shapes: [{type: cone}]\n"); },
              {"objects[0].shapes[0].type", "cone"});
  expectError([&] { load("objects:\n  - name: a\n    shapes: [{type: box, size: [1, -1, 1]}]\n"); },
              {"objects[0].shapes[0].size"});
  expectError([&] { load("objects:\n  - name: a\n    segmentation: pixel\n"); },
              {"segmentation", "pixel"});
  expectError([&] { load("objects:\n  - {name: a}\n  - {name: a}\n"); }, {"duplicate", "'a'"});
  expectError([&] { load("include: [nowhere.yaml]\n"); },
              {"bad.yaml", "nowhere.yaml", "not found"});
  expectError([&] { load("objects: [\n"); }, {"bad.yaml", "syntax"});
  expectError([&] { load("map_bounds: {min: [0, 0, 0], max: [1, -1, 1]}\n"); }, {"map_bounds"});
  expectError([&] { load("target: {objects: [ghost]}\n"); }, {"ghost"});
  write("loop_a.yaml", "include: loop_b.yaml\n");
  write("loop_b.yaml", "include: loop_a.yaml\n");
  expectError([&] { loadSceneYaml((dir_ / "loop_a.yaml").string()); }, {"cycle"});
  expectError([&] { loadSceneYaml((dir_ / "absent.yaml").string()); }, {"absent.yaml"});
}

TEST_F(Loaders, SdfWorldWithPrimitivesMeshNestedModelsIncludeAndMarkers) {
  write("models/statue/meshes/tri.obj", kObj);
  write(
      "models/aruco_visual_marker_12/model.config",
      R"(<?xml version="1.0"?><model><name>aruco_visual_marker_12</name><version>1.0</version><sdf version="1.7">model.sdf</sdf></model>)");
  write("models/aruco_visual_marker_12/model.sdf", R"(<?xml version="1.0"?>
<sdf version="1.7"><model name="aruco_visual_marker_12"><static>true</static>
  <link name="marker"><visual name="v"><geometry><box><size>0.2 0.2 0.2</size></box></geometry></visual></link>
</model></sdf>)");
  const std::string world = write("world.sdf", R"(<?xml version="1.0"?>
<sdf version="1.7">
  <world name="testworld">
    <model name="crate">
      <static>true</static>
      <pose>1 0 0 0 0 0</pose>
      <link name="body">
        <pose>0 0 0.5 0 0 0</pose>
        <visual name="v"><geometry><box><size>1 1 1</size></box></geometry></visual>
        <collision name="c"><geometry><box><size>1 1 1</size></box></geometry></collision>
      </link>
    </model>
    <model name="post">
      <static>true</static>
      <link name="l"><pose>0 3 1 0 0 0</pose>
        <visual name="v"><geometry><cylinder><radius>0.2</radius><length>2</length></cylinder></geometry></visual>
      </link>
    </model>
    <model name="statue">
      <static>true</static>
      <pose>-2 0 0 0 0 1.5707963267948966</pose>
      <link name="l"><visual name="v"><geometry><mesh><uri>model://statue/meshes/tri.obj</uri><scale>2 2 2</scale></mesh></geometry></visual></link>
    </model>
    <model name="lost">
      <static>true</static>
      <link name="l"><visual name="v"><geometry><mesh><uri>model://nothing/x.dae</uri></mesh></geometry></visual></link>
    </model>
    <include><uri>model://aruco_visual_marker_12</uri><pose>0 -3 0.5 0 0 0</pose></include>
    <model name="outer">
      <static>true</static>
      <pose>5 0 0 0 0 0</pose>
      <model name="inner"><pose>0 1 0 0 0 0</pose>
        <link name="l"><pose>0 0 1 0 0 0</pose><visual name="v"><geometry><sphere><radius>0.3</radius></sphere></geometry></visual></link>
      </model>
    </model>
  </world>
</sdf>)");
  const std::string labels = write("labels.yaml", R"(
rules:
  - {pattern: "statue*", label: plant}
  - {pattern: "crate::*", label: rubble, segmentation: marker}
)");
  SceneLoadOptions options;
  options.search_path = {(dir_ / "models").string()};
  options.label_map_file = labels;
  SceneLoadReport report;
  const Scene s = loadSdf(world, options, &report);
  EXPECT_EQ(s.name, "testworld");
  auto bounds = [&](const std::string& name) {
    const ObjectId id = s.findObject(name);
    EXPECT_NE(id, kNoObject) << name;
    AlignedBox b{Vec3::Constant(1e9), Vec3::Constant(-1e9)};
    for (std::size_t i = 0; i < s.numTriangles(); ++i) {
      if (s.tags()[i].object != id) continue;
      for (int k = 0; k < 3; ++k) {
        b.min = b.min.cwiseMin(s.corner(i, k));
        b.max = b.max.cwiseMax(s.corner(i, k));
      }
    }
    return b;
  };
  // Box: model pose (1, 0, 0) * link pose (0, 0, 0.5); its collision is a separate invisible
  // object.
  EXPECT_LT((bounds("crate::body").center() - Vec3(1, 0, 0.5)).norm(), 1e-6);
  EXPECT_FALSE(s.object(s.findObject("crate::body")).collision);
  EXPECT_TRUE(s.object(s.findObject("crate::body/collision")).collision);
  EXPECT_FALSE(s.object(s.findObject("crate::body/collision")).visible);
  EXPECT_EQ(s.object(s.findObject("crate::body")).label, *s.labels().value("rubble"));
  EXPECT_EQ(s.object(s.findObject("crate::body")).mode, SegmentationMode::kMarker);
  EXPECT_LT((bounds("post::l").center() - Vec3(0, 3, 1)).norm(), 1e-6);
  EXPECT_NEAR(bounds("post::l").size().z(), 2.0, 1e-6);
  // Mesh via model://, scaled 2 and rotated 90 degrees: the unit quad spans x in [-4, -2], y in [0,
  // 2].
  const AlignedBox statue = bounds("statue::l");
  EXPECT_NEAR(statue.min.x(), -4.0, 1e-6);
  EXPECT_NEAR(statue.max.y(), 2.0, 1e-6);
  EXPECT_EQ(s.object(s.findObject("statue::l")).label, *s.labels().value("plant"));
  // Nested: outer (5, 0, 0) * inner (0, 1, 0) * link (0, 0, 1).
  EXPECT_LT((bounds("outer::inner::l").center() - Vec3(5, 1, 1)).norm(), 1e-6);
  // Included ArUco marker model: id 12 -> label index 11 (dog).
  const ObjectId marker = s.findObject("aruco_visual_marker_12::marker");
  ASSERT_NE(marker, kNoObject);
  EXPECT_EQ(s.object(marker).label, 12);
  EXPECT_EQ(s.labels().name(11), "dog");
  EXPECT_LT((bounds("aruco_visual_marker_12::marker").center() - Vec3(0, -3, 0.5)).norm(), 1e-6);
  // The missing mesh is reported by name and skipped; strict makes it an error.
  bool reported = false;
  for (const auto& w : report.warnings)
    reported |= w.find("model://nothing/x.dae") != std::string::npos;
  EXPECT_TRUE(reported);
  options.strict = true;
  expectError([&] { loadSdf(world, options); }, {"world.sdf", "model://nothing/x.dae"});
  // GAZEBO_MODEL_PATH is searched too.
  options.strict = false;
  options.search_path.clear();
  setenv("GAZEBO_MODEL_PATH", (dir_ / "models").c_str(), 1);
  EXPECT_NO_THROW(loadSdf(world, options));
  unsetenv("GAZEBO_MODEL_PATH");
}

/// A small SDF world: two human-named links, a dog marker, a crate with a collision.
const char* kLabelledWorld = R"(<?xml version="1.0"?>
<sdf version="1.7">
  <world name="labelled">
    <model name="ground"><static>true</static>
      <link name="l"><visual name="v"><geometry><box><size>8 8 0.1</size></box></geometry></visual></link>
    </model>
    <model name="human_a"><static>true</static><pose>2 0 0.2 0 0 0</pose>
      <link name="body">
        <visual name="v"><geometry><box><size>0.4 1.2 0.3</size></box></geometry></visual>
        <collision name="c"><geometry><box><size>0.4 1.2 0.3</size></box></geometry></collision>
      </link>
    </model>
    <model name="human_b"><static>true</static><pose>-2 0 0.2 0 0 0</pose>
      <link name="body"><visual name="v"><geometry><box><size>0.4 1.2 0.3</size></box></geometry></visual></link>
    </model>
    <model name="pet"><static>true</static><pose>0 2 0.2 0 0 0</pose>
      <link name="body"><visual name="v"><geometry><box><size>0.6 0.3 0.4</size></box></geometry></visual></link>
    </model>
  </world>
</sdf>)";

const char* kHumanLabels = R"(
rules:
  - {pattern: "human_*", label: human}
  - {pattern: "pet::*", label: dog}
)";

std::vector<std::string> targetNames(const Scene& s) {
  std::vector<std::string> names;
  for (ObjectId id : s.targets) names.push_back(s.object(id).name);
  std::sort(names.begin(), names.end());
  return names;
}

TEST_F(Loaders, TargetObjectsBindToLabelsFromEverySource) {
  const std::string world = write("world.sdf", kLabelledWorld);
  const std::string labels = write("labels.yaml", kHumanLabels);
  // A bare SDF world labelled by the label map: the default target label 'human' binds to the
  // visible human objects (not to the invisible collision object).
  SceneLoadOptions options;
  options.label_map_file = labels;
  const Scene sdf = loadSceneFile(world, options);
  EXPECT_EQ(targetNames(sdf), (std::vector<std::string>{"human_a::body", "human_b::body"}));
  EXPECT_NO_THROW(sdf.validate());
  // The same through loadScene (the CLI's entry point).
  EXPECT_EQ(loadScene(world, options).targets.size(), 2u);
  // A YAML scene that includes the world, names its label map and searches for the dog: the
  // target binds after the include is labelled, to the dog only.
  const std::string yaml = write("scene.yaml", R"(
include: world.sdf
label_map: labels.yaml
target: {label: dog}
)");
  const Scene dog = loadSceneFile(yaml);
  EXPECT_EQ(targetNames(dog), (std::vector<std::string>{"pet::body"}));
  EXPECT_EQ(loadSceneYaml(yaml).targets.size(), 1u);
  // Explicit target objects are kept as given.
  const std::string explicit_target = write("explicit.yaml", R"(
include: world.sdf
label_map: labels.yaml
target: {label: human, objects: [human_b::body]}
)");
  EXPECT_EQ(targetNames(loadSceneFile(explicit_target)),
            (std::vector<std::string>{"human_b::body"}));
  // Without a label map nothing is labelled human: no target object (Mission refuses it).
  EXPECT_TRUE(loadSceneFile(world).targets.empty());
  // parseSceneYaml binds too.
  EXPECT_EQ(
      parseSceneYaml("include: world.sdf\nlabel_map: labels.yaml\n", "inline.yaml", dir_.string())
          .targets.size(),
      2u);
}

TEST_F(Loaders, SdfByRelativePathDirectlyAndThroughYamlInclude) {
  write("worlds/models/crate/model.sdf", R"(<?xml version="1.0"?>
<sdf version="1.7"><model name="crate"><static>true</static>
  <link name="l"><visual name="v"><geometry><box><size>1 1 1</size></box></geometry></visual></link>
</model></sdf>)");
  write(
      "worlds/models/crate/model.config",
      R"(<?xml version="1.0"?><model><name>crate</name><sdf version="1.7">model.sdf</sdf></model>)");
  write("worlds/world.sdf", R"(<?xml version="1.0"?>
<sdf version="1.7"><world name="rel">
  <include><uri>model://crate</uri><pose>1 0 0.5 0 0 0</pose></include>
  <model name="human_a"><static>true</static>
    <link name="l"><visual name="v"><geometry><box><size>0.4 1.2 0.3</size></box></geometry></visual></link>
  </model>
</world></sdf>)");
  write("worlds/labels.yaml", kHumanLabels);
  write("worlds/scene.yaml", "include: world.sdf\nsearch_path: models\nlabel_map: labels.yaml\n");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_);
  SceneLoadOptions options;
  options.search_path = {"worlds/models"};
  std::size_t direct = 0, included = 0, from_inside = 0;
  std::vector<std::string> included_targets;
  try {
    direct = loadSceneFile("worlds/world.sdf", options).numTriangles();
    const Scene s = loadSceneFile("worlds/scene.yaml");
    included = s.numTriangles();
    included_targets = targetNames(s);
    fs::current_path(dir_ / "worlds");
    options.search_path = {"models"};
    from_inside = loadScene("world.sdf", options).numTriangles();  // the issue's exact case
  } catch (const Error& e) {
    ADD_FAILURE() << e.what();
  }
  fs::current_path(cwd);
  EXPECT_EQ(direct, 24u);  // the included crate and the human: two boxes
  EXPECT_EQ(included, 24u);
  EXPECT_EQ(from_inside, 24u);
  EXPECT_EQ(included_targets, (std::vector<std::string>{"human_a::l"}));
}

TEST_F(Loaders, YamlSearchPathAndLabelMapKeys) {
  write("assets/meshes/quad.obj", kObj);
  write("assets/labels.yaml", kHumanLabels);
  write("world.sdf", kLabelledWorld);
  // search_path (a string or a list, relative to the file) finds meshes and includes.
  const std::string path = write("sub/scene.yaml", R"(
include: world.sdf
search_path: [../assets, ..]
label_map: ../assets/labels.yaml
objects:
  - name: quad
    shapes: [{type: mesh, file: meshes/quad.obj}]
)");
  SceneLoadReport report;
  const Scene s = loadSceneYaml(path, {}, &report);
  EXPECT_TRUE(report.warnings.empty());
  EXPECT_EQ(s.object(s.findObject("quad")).num_triangles, 2u);
  EXPECT_EQ(s.targets.size(), 2u);
  // The file's label map wins over the caller's (the nearest scene file decides).
  const std::string other = write("other.yaml", "rules: [{pattern: 'pet*', label: human}]\n");
  SceneLoadOptions options;
  options.label_map_file = other;
  EXPECT_EQ(loadSceneYaml(path, options).targets.size(), 2u);
  // Errors name the file, the key and what was looked for.
  expectError([&] { loadSceneYaml(write("bad1.yaml", "search_path: nowhere\n")); },
              {"bad1.yaml", "search_path", "nowhere", "not a directory"});
  expectError([&] { loadSceneYaml(write("bad2.yaml", "label_map: none.yaml\n")); },
              {"bad2.yaml", "label_map", "none.yaml", "not found"});
  expectError([&] { loadSceneYaml(write("bad3.yaml", "search_path: [[a]]\n")); },
              {"bad3.yaml", "search_path"});
  expectError([&] { loadSceneYaml(write("bad4.yaml", "label_map: ''\n")); },
              {"bad4.yaml", "label_map", "must not be empty"});
}

TEST_F(Loaders, SdfMarkerIdsFromLinkAndMaterialNames) {
  const std::string world = write("markers.sdf", R"(<?xml version="1.0"?>
<sdf version="1.7"><world name="markers">
  <model name="earthquake"><static>true</static>
    <link name="ground"><visual name="v"><geometry><box><size>8 8 0.1</size></box></geometry></visual></link>
    <link name="marker_12_1"><pose>1 0 0.5 0 0 0</pose>
      <visual name="v"><geometry><box><size>0.2 0.2 0.2</size></box></geometry></visual></link>
    <link name="marker_1_3"><pose>2 0 0.5 0 0 0</pose>
      <visual name="v"><geometry><box><size>0.2 0.2 0.2</size></box></geometry></visual></link>
    <link name="marker_19_1"><pose>3 0 0.5 0 0 0</pose>
      <visual name="v"><geometry><box><size>0.2 0.2 0.2</size></box></geometry>
        <material><script><uri>model://aruco_visual_marker_2/materials/scripts</uri>
          <name>ArucoVisualMarker2/Marker</name></script></material></visual></link>
    <link name="cube"><pose>4 0 0.5 0 0 0</pose>
      <visual name="v"><geometry><box><size>0.2 0.2 0.2</size></box></geometry>
        <material><script><uri>model://aruco_visual_marker_10/materials/scripts</uri><name>ArucoVisualMarker10/Marker</name></script></material></visual></link>
    <link name="marker_19_2"><pose>5 0 0.5 0 0 0</pose>
      <visual name="v"><geometry><box><size>0.2 0.2 0.2</size></box></geometry></visual></link>
    <link name="marker_99_1"><pose>6 0 0.5 0 0 0</pose>
      <visual name="v"><geometry><box><size>0.2 0.2 0.2</size></box></geometry></visual></link>
    <link name="marker_board"><pose>7 0 0.5 0 0 0</pose>
      <visual name="v"><geometry><box><size>0.2 0.2 0.2</size></box></geometry></visual></link>
  </model>
</world></sdf>)");
  const std::string labels = write("ids.yaml", "marker_ids: {19: rope}\n");
  SceneLoadOptions options;
  options.label_map_file = labels;
  SceneLoadReport report;
  const Scene s = loadSdf(world, options, &report);
  auto labelOf = [&](const std::string& link) {
    const ObjectId id = s.findObject("earthquake::" + link);
    EXPECT_NE(id, kNoObject) << link;
    const SegmentationValue v = id == kNoObject ? kBackground : s.object(id).label;
    return v == kBackground ? std::string("-") : s.labels().name(v - 1u);
  };
  EXPECT_EQ(labelOf("marker_12_1"), "dog");     // id 12 from the link name
  EXPECT_EQ(labelOf("marker_1_3"), "human");    // id 1
  EXPECT_EQ(labelOf("marker_19_1"), "helmet");  // the material's id 2 wins over the name's 19
  EXPECT_EQ(labelOf("cube"), "flashlight");     // id 10 from the material alone
  EXPECT_EQ(labelOf("marker_19_2"), "rope");    // the label map's marker_ids table
  EXPECT_EQ(labelOf("marker_99_1"), "-");       // out of the label set: warned, unlabelled
  EXPECT_EQ(labelOf("marker_board"), "-");      // no id in the name
  EXPECT_EQ(labelOf("ground"), "-");
  bool warned = false;
  for (const auto& w : report.warnings)
    warned |= w.find("marker_99_1") != std::string::npos && w.find("99") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_EQ(targetNames(loadSceneFile(world, options)),
            (std::vector<std::string>{"earthquake::marker_1_3"}));
  // A bad marker_ids key names the file and the key.
  options.label_map_file = write("bad_ids.yaml", "marker_ids: {x3: rope}\n");
  expectError([&] { loadSdf(world, options); }, {"bad_ids.yaml", "x3", "integer >= 0"});
}

TEST_F(Loaders, GazeboWorldWithAbsoluteIncludePathsFromAnotherMachine) {
  // tests/data/worlds/rubble_room: includes by /home/alice/gazebo_models/<model>, a mesh by an
  // absolute file:// URI; the models are found under the search path by their trailing parts.
  const std::string dir = std::string(STEM_TEST_DATA_DIR) + "/worlds/rubble_room";
  SceneLoadReport report;
  const Scene s = loadSceneFile(dir + "/rubble_room.yaml", {}, &report);
  for (const auto& w : report.warnings) ADD_FAILURE() << "warning: " << w;
  EXPECT_NO_THROW(s.validate());
  EXPECT_EQ(targetNames(s),
            (std::vector<std::string>{"lying_human::body", "lying_human::marker_1_1",
                                      "lying_human::marker_1_2"}));
  auto labelOf = [&](const std::string& name) {
    const ObjectId id = s.findObject(name);
    EXPECT_NE(id, kNoObject) << name;
    return id == kNoObject || s.object(id).label == kBackground
               ? std::string("-")
               : s.labels().name(s.object(id).label - 1u);
  };
  EXPECT_EQ(labelOf("crate_1::body"), "rubble");
  EXPECT_EQ(labelOf("clues::marker_3_1"), "blood");
  EXPECT_EQ(labelOf("clues::marker_12_1"), "dog");
  EXPECT_EQ(labelOf("walls::north"), "-");
  EXPECT_EQ(s.object(s.findObject("crate_2::body")).num_triangles, 12u);  // the OBJ cube
  // Without the search path the includes cannot be found: an SDF error naming the world.
  expectError([&] { loadSceneFile(dir + "/rubble_room.sdf"); }, {"rubble_room.sdf"});
  SceneLoadOptions options;
  options.search_path = {dir + "/models"};
  options.label_map_file = dir + "/labels.yaml";
  EXPECT_EQ(loadSceneFile(dir + "/rubble_room.sdf", options).targets.size(), 3u);
}

TEST_F(Loaders, SdfPosesRelativeToOtherFrames) {
  const std::string world = write("relative.sdf", R"(<?xml version="1.0"?>
<sdf version="1.8">
  <world name="relative">
    <frame name="corner"><pose>10 0 0 0 0 0</pose></frame>
    <model name="rack">
      <static>true</static>
      <pose relative_to="corner">0 2 0 0 0 1.5707963267948966</pose>
      <link name="base"><pose>1 0 0 0 0 0</pose>
        <visual name="v"><geometry><box><size>0.2 0.2 0.2</size></box></geometry></visual>
      </link>
      <link name="shelf"><pose relative_to="base">0 0 1 0 0 0</pose>
        <visual name="v"><pose relative_to="base">0.5 0 0 0 0 0</pose>
          <geometry><box><size>0.2 0.2 0.2</size></box></geometry></visual>
      </link>
    </model>
  </world>
</sdf>)");
  const Scene s = loadSdf(world, SceneLoadOptions{});
  auto centre = [&](const std::string& name) {
    const ObjectId id = s.findObject(name);
    EXPECT_NE(id, kNoObject) << name;
    Vec3 sum = Vec3::Zero();
    int n = 0;
    for (std::size_t i = 0; i < s.numTriangles(); ++i) {
      if (s.tags()[i].object != id) continue;
      for (int k = 0; k < 3; ++k, ++n) sum += s.corner(i, k);
    }
    return Vec3(sum / std::max(n, 1));
  };
  // rack = corner (10, 0, 0) * (0, 2, 0, yaw 90 deg); base 1 m along the rack's x = world +y.
  EXPECT_LT((centre("rack::base") - Vec3(10, 3, 0)).norm(), 1e-6);
  // shelf 1 m above base; its visual 0.5 m along base's x (world +y) at the base's height.
  EXPECT_LT((centre("rack::shelf") - Vec3(10, 3.5, 0)).norm(), 1e-6);
  // An unknown frame is an error naming the file and the element.
  const std::string bad = write("bad_relative.sdf", R"(<?xml version="1.0"?>
<sdf version="1.8"><world name="w"><model name="m"><static>true</static>
  <link name="l"><pose relative_to="nowhere">0 0 0 0 0 0</pose>
    <visual name="v"><geometry><box><size>1 1 1</size></box></geometry></visual></link>
</model></world></sdf>)");
  expectError([&] { loadSdf(bad, SceneLoadOptions{}); }, {"bad_relative.sdf"});
}

TEST_F(Loaders, SdfErrors) {
  expectError([&] { loadSdf((dir_ / "none.sdf").string()); }, {"none.sdf", "not found"});
  expectError(
      [&] { loadSdf(write("broken.sdf", "<sdf version='1.7'><world name='w'><model name='m'>")); },
      {"broken.sdf"});
  expectError(
      [&] {
        loadSdf(write("empty.world",
                      "<?xml version='1.0'?><sdf version='1.7'><world name='w'></world></sdf>"));
      },
      {"empty.world", "no triangles"});
  SceneLoadOptions options;
  options.label_map_file = write("labels.yaml", "rules:\n  - {pattern: a, lable: b}\n");
  expectError(
      [&] {
        loadSdf(write("one.sdf",
                      "<?xml version='1.0'?><sdf version='1.7'><model name='m'><link "
                      "name='l'><visual name='v'><geometry><box><size>1 1 "
                      "1</size></box></geometry></visual></link></model></sdf>"),
                options);
      },
      {"labels.yaml", "rules[0]"});
}

std::string pcdHeader(const char* data, int points) {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 "
         "1 1\nWIDTH " +
         std::to_string(points) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(points) + "\nDATA " + data + "\n";
}

TEST_F(Loaders, PcdAsciiAndBinary) {
  const std::string ascii = write(
      "a.pcd", pcdHeader("ascii", 3) + "0.05 0.05 0.05 1\n0.06 0.07 0.02 1\n1.05 0.05 0.05 1\n");
  const auto points = loadPcdPoints(ascii);
  ASSERT_EQ(points.size(), 3u);
  EXPECT_NEAR(points[2].x(), 1.05, 1e-6);
  const Scene a = loadPcdScene(ascii, 0.1, "rubble");
  EXPECT_EQ(a.numTriangles(), 24u);  // two occupied voxels
  EXPECT_EQ(a.objects()[0].label, *a.labels().value("rubble"));
  const AlignedBox g = a.geometryBounds();
  EXPECT_NEAR(g.min.x(), 0.0, 1e-6);
  EXPECT_NEAR(g.max.x(), 1.1, 1e-6);
  std::string bin = pcdHeader("binary", 3);
  const float values[12] = {0.05f, 0.05f, 0.05f, 1, 0.06f, 0.07f, 0.02f, 1, 1.05f, 0.05f, 0.05f, 1};
  bin.append(reinterpret_cast<const char*>(values), sizeof(values));
  const Scene b = loadPcdScene(write("b.pcd", bin), 0.1);
  EXPECT_EQ(b.vertices(), a.vertices());
  // Through the generic entry point by extension.
  SceneLoadOptions options;
  options.pcd_voxel_m = 0.5;
  EXPECT_EQ(loadSceneFile(ascii, options).numTriangles(), 24u);
}

TEST_F(Loaders, PcdErrors) {
  expectError([&] { loadPcdPoints(write("t.pcd", pcdHeader("ascii", 3) + "0 0 0 1\n")); },
              {"t.pcd", "truncated"});
  std::string bin = pcdHeader("binary", 2) + std::string(20, '\0');
  expectError([&] { loadPcdPoints(write("tb.pcd", bin)); }, {"tb.pcd", "truncated"});
  expectError([&] { loadPcdPoints(write("c.pcd", pcdHeader("binary_compressed", 1))); },
              {"binary_compressed"});
  expectError([&] { loadPcdPoints(write("n.pcd", pcdHeader("ascii", 1) + "0 zero 0 1\n")); },
              {"n.pcd", "zero"});
  expectError([&] { loadPcdPoints(write("h.pcd", "VERSION 0.7\nFIELDS x y\n")); },
              {"h.pcd", "DATA"});
  expectError([&] { loadPcdPoints(write("k.pcd", "VERSION 0.7\nCOLOUR red\n")); },
              {"k.pcd", "COLOUR"});
  expectError([&] { loadPcdScene(write("ok.pcd", pcdHeader("ascii", 1) + "0 0 0 1\n"), -1.0); },
              {"voxel"});
  expectError([&] { loadSceneFile(write("x.xyz", "1 2 3\n")); },
              {"x.xyz", "unknown scene file type"});
}

}  // namespace
}  // namespace stem::sim
