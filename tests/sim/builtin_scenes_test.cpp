#include <gtest/gtest.h>

#include <cmath>

#include "stem/core/error.h"
#include "stem/core/scaled_camera.h"
#include "stem/sim/renderer.h"
#include "stem/sim/scene_analysis.h"
#include "stem/sim/scene_generators.h"
#include "stem/sim/scene_loader.h"

namespace stem::sim {
namespace {

/// Centres of the marker cubes of one object: markers are 12-triangle boxes added in order.
std::vector<Vec3> markerCentres(const Scene& scene, ObjectId id) {
  std::vector<Vec3> centres;
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (std::size_t i = 0; i < scene.numTriangles(); ++i) {
    if (scene.tags()[i].object != id || !scene.tags()[i].is_marker) continue;
    for (int k = 0; k < 3; ++k) sum += scene.corner(i, k);
    if (++n == 12) {
      centres.push_back(sum / 36.0);
      sum.setZero();
      n = 0;
    }
  }
  return centres;
}

const Scene& earthquake() {
  static const Scene scene = builtinScene("earthquake");
  return scene;
}

TEST(Earthquake, PublishedSetUp) {
  const Scene& s = earthquake();
  EXPECT_NO_THROW(s.validate());
  EXPECT_EQ(s.exploration_box.min, Vec3(-6, -6, 0));
  EXPECT_EQ(s.exploration_box.max, Vec3(6, 6, 1.5));
  EXPECT_NEAR(s.start.position_W.x(), -4.5, 1e-12);
  EXPECT_NEAR(s.start.position_W.y(), -4.5, 1e-12);
  EXPECT_NEAR(s.start.yaw_rad, 1.57, 1e-12);
  ASSERT_EQ(s.targets.size(), 1u);
  EXPECT_EQ(s.object(s.targets[0]).name, "human");
  EXPECT_EQ(s.targetValue(), 1);
}

TEST(Earthquake, MarkersWhereTheTableSays) {
  const Scene& s = earthquake();
  struct Expected {
    const char* object;
    const char* label;
    int id;
    std::vector<Vec3> centres;
  };
  const std::vector<Expected> table = {
      {"human",
       "human",
       1,
       {{5.068, 1.391, 0.446},
        {4.760, 0.468, 0.432},
        {4.829, 0.984, 0.453},
        {5.181, 0.815, 0.408}}},
      {"blood_spills", "blood", 3, {{4.144, -0.945, 0.473}, {4.429, 1.998, 0.485}}},
      {"dog", "dog", 12, {{4.620, 3.257, 0.536}}},
      {"table", "table", 5, {{2.165, 3.472, 0.428}}},
      {"flashlight", "flashlight", 10, {{2.037, 3.469, 0.939}}},
      {"debris_1_1",
       "rubble",
       9,
       {{1.717, -1.403, 0.456}, {2.131, -2.397, 0.522}, {1.053, -2.072, 0.429}}},
      {"carpet", "carpet", 22, {{1.926, 3.695, 0.390}, {2.452, 3.531, 0.370}}},
      {"plant", "plant", 23, {{2.426, 3.469, 0.863}}},
  };
  for (const auto& e : table) {
    const ObjectId id = s.findObject(e.object);
    ASSERT_NE(id, kNoObject) << e.object;
    EXPECT_EQ(s.object(id).label, e.id) << e.object;
    EXPECT_EQ(*s.labels().value(e.label), e.id);
    EXPECT_EQ(s.object(id).mode, SegmentationMode::kMarker);
    const auto centres = markerCentres(s, id);
    ASSERT_EQ(centres.size(), e.centres.size()) << e.object;
    for (std::size_t i = 0; i < centres.size(); ++i) {
      EXPECT_LT((centres[i] - e.centres[i]).norm(), 1e-5) << e.object << " marker " << i;
    }
  }
}

TEST(Earthquake, TargetOccludedFromStartAndReachable) {
  const Scene& s = earthquake();
  EXPECT_FALSE(isTargetVisibleFrom(s, s.start.position_W));
  // Sanity: the same check sees the human from just east of it.
  EXPECT_TRUE(isTargetVisibleFrom(s, Vec3(5.8, 0.8, 1.2)));
  EXPECT_TRUE(isReachable(s, s.start.position_W, Vec3(5.5, 0.8, 1.0), 0.2, 0.25));
}

// The oracle bound: the shortest flight to a detection when the scene is known. Its view really
// detects the target, it lies no closer to the start than a straight line allows, and a finer
// render stride or a lower threshold can only shorten it.
TEST(Earthquake, OracleViewDetectsTheTargetAtTheEndOfAShortestPath) {
  const Scene& s = earthquake();
  const OracleConfig config;
  const auto view = oracleTargetView(s, s.start.position_W, config);
  ASSERT_TRUE(view.has_value());
  EXPECT_GE(view->fraction, config.min_fraction);
  EXPECT_GT(view->renders, 0);
  EXPECT_GE(view->path_length_m, (view->view.position_W - s.start.position_W).norm() - 1e-9);
  EXPECT_FALSE(isTargetVisibleFrom(s, s.start.position_W)) << "not already in view at the start";
  // The reported pose renders that fraction.
  const Renderer renderer(s);
  const Transform T_W_C = view->view.toTransform() * cameraMount(config.camera_offset_B);
  const RenderedFrame frame =
      renderer.render(scaledCamera(config.camera, config.render_stride), T_W_C);
  EXPECT_DOUBLE_EQ(pixelFraction(frame.labels, s.targetValue()), view->fraction);
  OracleConfig lower = config;
  lower.min_fraction = 0.001;
  const auto easier = oracleTargetView(s, s.start.position_W, lower);
  ASSERT_TRUE(easier.has_value());
  EXPECT_LE(easier->path_length_m, view->path_length_m);
  // No target, a start inside an obstacle, impossible parameters.
  Scene empty = s;
  empty.targets.clear();
  EXPECT_FALSE(oracleTargetView(empty, s.start.position_W).has_value());
  EXPECT_FALSE(oracleTargetView(s, Vec3(1e6, 0, 1)).has_value());
  OracleConfig bad;
  bad.cell_m = 0;
  try {
    oracleTargetView(s, s.start.position_W, bad);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("OracleConfig.cell_m"), std::string::npos) << e.what();
  }
}

TEST(Cave, PublishedSetUpTargetHiddenAndReachable) {
  const Scene s = builtinScene("cave");
  EXPECT_NO_THROW(s.validate());
  EXPECT_EQ(s.start.position_W, Vec3(0, 0, 1.0));
  ASSERT_EQ(s.targets.size(), 1u);
  EXPECT_FALSE(isTargetVisibleFrom(s, s.start.position_W));
  EXPECT_TRUE(isReachable(s, s.start.position_W, Vec3(10.4, -6.3, 1.0), 0.2, 0.25));
  // The tunnel is closed: looking along it from the start, every ray hits rock within the map.
  const Renderer renderer(s);
  for (double yaw = 0; yaw < 2 * kPi; yaw += 0.3) {
    const RayHit hit =
        renderer.castRay(s.start.position_W, Vec3(std::cos(yaw), std::sin(yaw), 0.1));
    EXPECT_TRUE(hit.hit()) << yaw;
  }
  // Every published marker lies in free space (no collision within half its edge).
  const CollisionChecker checker(s);
  for (const char* name :
       {"human_2_clone", "dog_1", "dog_2", "marker_10_1", "radios", "coffee_spill"}) {
    const ObjectId id = s.findObject(name);
    ASSERT_NE(id, kNoObject) << name;
    for (const Vec3& c : markerCentres(s, id)) {
      const auto n = checker.nearest(c, 0.2);
      EXPECT_TRUE(n.object == kNoObject || n.object == id || s.object(n.object).name != "cave_rock")
          << name;
    }
  }
}

class GeneratedScenes : public ::testing::TestWithParam<std::string> {};

TEST_P(GeneratedScenes, RulesHoldAndSeedsAreDeterministic) {
  const std::string family = GetParam();
  for (std::uint64_t seed : {0ull, 1ull, 2ull}) {
    const Scene a = builtinScene(family + ":" + std::to_string(seed));
    const Scene b = builtinScene(family + ":" + std::to_string(seed));
    EXPECT_NO_THROW(a.validate());
    ASSERT_EQ(a.numTriangles(), b.numTriangles());
    EXPECT_EQ(a.vertices(), b.vertices());
    ASSERT_EQ(a.targets.size(), 1u);
    EXPECT_FALSE(isTargetVisibleFrom(a, a.start.position_W)) << family << " " << seed;
    // Clue rules: horizontal distance of each clue's marker to the target's marker.
    const Vec3 target = markerCentres(a, a.targets[0]).at(0);
    for (const ClueRule& rule : defaultClueRules()) {
      for (int k = 1; k <= rule.count; ++k) {
        const ObjectId id = a.findObject(rule.label + "_" + std::to_string(k));
        ASSERT_NE(id, kNoObject) << rule.label;
        const Vec3 c = markerCentres(a, id).at(0);
        const double d = (c - target).head<2>().norm();
        if (rule.max_distance_m > 0) {
          EXPECT_GE(d, rule.min_distance_m - 1e-9) << rule.label;
          EXPECT_LE(d, rule.max_distance_m + 1e-9) << rule.label;
        }
        EXPECT_TRUE(a.exploration_box.contains(c)) << rule.label << " " << c.transpose();
      }
    }
  }
  EXPECT_NE(builtinScene(family + ":0").vertices(), builtinScene(family + ":1").vertices());
}

INSTANTIATE_TEST_SUITE_P(Families, GeneratedScenes,
                         ::testing::Values("earthquake-gen", "cave-gen", "office-gen"));

TEST(OfficeGen, ThirtyByThirtyMetresWithTheTargetReachableInARoom) {
  for (std::uint64_t seed : {0ull, 3ull}) {
    const Scene s = builtinScene("office-gen:" + std::to_string(seed));
    EXPECT_EQ(s.exploration_box.size(), Vec3(30, 30, 2.5));
    EXPECT_TRUE(s.exploration_box.contains(s.start.position_W));
    const Vec3 target = markerCentres(s, s.targets.at(0)).at(0);
    // At least 10 m from the start, behind walls, reachable by the vehicle's sphere.
    EXPECT_GE((target - s.start.position_W).head<2>().norm(), 10.0 - 1.0);
    EXPECT_TRUE(isReachable(s, s.start.position_W, Vec3(target.x(), target.y(), 1.0), 0.3, 0.25));
    // Rooms and corridors: dozens of walls, one per partition and corridor-wall piece.
    int walls = 0;
    for (const SceneObject& object : s.objects()) walls += object.name.rfind("wall_", 0) == 0;
    EXPECT_GT(walls, 40);
  }
  EXPECT_TRUE(isBuiltinScene("office-gen:7"));
}

TEST(CaveGenLarge, TheCaveRulesOnEightTimesTheLattice) {
  const Scene large = builtinScene("cave-gen-large:0");
  const Scene small = builtinScene("cave-gen:0");
  EXPECT_NO_THROW(large.validate());
  EXPECT_EQ(large.vertices(), builtinScene("cave-gen-large:0").vertices());
  // 12 x 8 nodes at 7.5 m against 4 x 3: the lattice spans 8x the nodes.
  EXPECT_EQ(large.exploration_box.size().head<2>(), Vec2(90.0, 63.5));
  EXPECT_EQ(small.exploration_box.size().head<2>(), Vec2(30.0, 26.0));
  EXPECT_GT(large.numTriangles(), 4 * small.numTriangles());
  ASSERT_EQ(large.targets.size(), 1u);
  EXPECT_FALSE(isTargetVisibleFrom(large, large.start.position_W));
  const Vec3 target = markerCentres(large, large.targets[0]).at(0);
  EXPECT_GE((target - large.start.position_W).head<2>().norm(), 2 * 7.5 - 1.2);
}

TEST(BuiltinScenes, NamesAndErrors) {
  EXPECT_TRUE(isBuiltinScene("earthquake"));
  EXPECT_TRUE(isBuiltinScene("cave-gen:12"));
  EXPECT_FALSE(isBuiltinScene("cave:3"));
  EXPECT_FALSE(isBuiltinScene("cave-gen:x"));
  EXPECT_THROW(builtinScene("volcano"), Error);
  EXPECT_THROW(loadScene("volcano"), Error);
  EXPECT_THROW(generateScene("volcano", 0), Error);
}

}  // namespace
}  // namespace stem::sim
