// The built-in cave scene (scene_generators.h).

#include "stem/sim/generator_parts.h"
#include "stem/sim/scene_generators.h"

namespace stem::sim {

using namespace detail;

// ---------------------------------------------------------------------------------------------
// The paper's cave section (stem_original.md 7.2).

Scene makeCaveScene() {
  Scene scene;
  scene.name = "cave";
  scene.description =
      "Paper's cave section: SubT cave tiles at 7.5 m pitch (procedural closed tunnels 3 m wide, "
      "2.6 m high), sitting human in the south tunnel, blood/dog/flashlight/radio/helmet markers; "
      "30 x 30 x 3 m map";
  scene.map_bounds = {Vec3(-1.0, -15.0, -0.2), Vec3(29.0, 15.0, 2.8)};
  scene.exploration_box = {Vec3(-1.0, -15.0, 0.0), Vec3(29.0, 15.0, 2.0)};
  scene.start = Pose{Vec3(0.0, 0.0, 1.0), 0.0};  // (0, 0, 0.05) after the 1 m take-off
  scene.target_label = "human";

  const double floor = -0.2, half_width = 1.5, height = 2.6, pitch = 7.5;
  // The carving grid covers the map plus the starting-area tile west of it.
  TunnelCarver carver({Vec3(-8.0, -15.0, -0.2), Vec3(29.0, 15.0, 2.8)}, 0.2, 0x5EEDCAFEULL, 0.2);
  auto tunnel = [&](Vec2 a, Vec2 b, double fa = -0.2, double fb = -0.2) {
    carver.add(TunnelSegment{a, b, fa, fb, half_width, height});
  };
  // Tile connections from the published tile list (centres, world frame).
  tunnel({-4, 0}, {3.5, 0});  // starting area -> straight-02
  tunnel({3.5, 0}, {11, 0});  // straight-02 -> 3-way (11, 0)
  tunnel({11, 0}, {11, 7.5});
  tunnel({11, 7.5}, {18.5, 7.5});  // corner-02
  tunnel({11, 0}, {11, -7.5});     // straight-05
  tunnel({11, -7.5}, {11, -15});
  tunnel({11, -15}, {18.5, -15});  // corner-01
  tunnel({18.5, 7.5}, {18.5, 0});  // straight-02 (18.5, 0)
  tunnel({18.5, 0}, {18.5, -7.5});
  tunnel({18.5, -7.5}, {18.5, -15});
  tunnel({18.5, 7.5}, {18.5, 15});                       // straight-02 (18.5, 15), leaves the map
  tunnel({18.5, -7.5}, {26, -7.5}, floor, floor);        // to the elevation tile
  tunnel({26, -7.5}, {29.5, -7.5}, floor, floor + 0.5);  // elevation: rises 1 m over a tile
  tunnel({18.5, -15}, {26, -15});                 // corner-01 (26, -15), turns south out of the map
  carver.add(Chamber{{-4, 0}, 3.2, floor, 3.0});  // starting area
  for (const Vec2& c : {Vec2(11, 0), Vec2(18.5, 7.5), Vec2(18.5, -7.5), Vec2(18.5, -15)}) {
    carver.add(Chamber{c, 2.75, floor, height});  // 3-way junctions
  }
  (void)pitch;
  // Published prop and marker positions get 0.45 m of clearance so none is inside rock.
  const std::vector<Vec3> published = {
      {10.355, -6.462, 0.1},   {9.957, -6.077, 0.565},  {10.963, -6.257, 0.596},
      {10.998, -0.371, 0.453}, {12.264, -3.719, 0.679}, {9.771, -4.359, 0.549},
      {11.281, -2.962, 0.945}, {13.061, -0.803, 0.717}, {9.736, 1.382, 0.452},
      {13.3, -1.0, 0.4},       {9.665, -4.462, 0.2},    {12.327, -3.625, 0.2},
      {11.10, -2.60, 0.88},    {10.69, -2.91, 0.80},    {9.78, -5.95, 0.3},
      {10.50, -5.20, 1.13},    {10.49, -4.46, 0.3},     {13.40, 8.94, 0.3},
      {11.208, -0.404, 0.136}, {9.732, 1.434, 0.1},     {19.78, -1.01, 0.3},
      {12.85, -13.78, 0.2}};
  for (const Vec3& p : published) carver.clear(p, 0.45);

  const ObjectId rock =
      scene.addObject({"cave_rock", scene.labelValue("wall"), SegmentationMode::kMarker});
  scene.addMesh(rock, carver.surface());

  auto box = [&](const std::string& name, const std::string& label, const Vec3& size,
                 const Vec3& center, double yaw, bool collision = true) {
    SceneObject o{name, label.empty() ? kBackground : scene.labelValue(label),
                  SegmentationMode::kMarker};
    o.collision = collision;
    const ObjectId id = scene.addObject(o);
    scene.addMesh(id, makeBox(size), placeYaw(center, yaw));
    return id;
  };
  auto marker = [&](const std::string& name, const std::string& label, const Vec3& c) {
    SceneObject o{name, scene.labelValue(label), SegmentationMode::kMarker};
    const ObjectId id = scene.addObject(o);
    scene.addMarkerCube(id, c, 0.2);
    return id;
  };
  // Target: rescue randy sitting x 0.35 (absent) -> a 1.0 x 0.4 x 0.6 m box under its two markers.
  const ObjectId human =
      box("human_2_clone", "human", Vec3(1.0, 0.4, 0.6), Vec3(10.46, -6.167, 0.1), -0.177);
  scene.addMarkerCube(human, Vec3(9.957, -6.077, 0.565), 0.2);
  scene.addMarkerCube(human, Vec3(10.963, -6.257, 0.596), 0.2);
  scene.targets.push_back(human);
  // Clues with their markers (published ids; marker_19_1 is textured as id 2 = helmet).
  const ObjectId spill =
      box("coffee_spill", "blood", Vec3(0.4, 0.4, 0.01), Vec3(11.208, -0.404, -0.19), 0.0, false);
  scene.addMarkerCube(spill, Vec3(10.998, -0.371, 0.453), 0.2);
  const ObjectId dog1 = box("dog_1", "dog", Vec3(0.7, 0.25, 0.45), Vec3(9.665, -4.462, 0.025), 1.2);
  scene.addMarkerCube(dog1, Vec3(9.771, -4.359, 0.549), 0.2);
  const ObjectId dog2 =
      box("dog_2", "dog", Vec3(0.7, 0.25, 0.45), Vec3(12.327, -3.625, 0.025), -0.4);
  scene.addMarkerCube(dog2, Vec3(12.264, -3.719, 0.679), 0.2);
  marker("marker_10_1", "flashlight", Vec3(11.281, -2.962, 0.945));
  const ObjectId radio = box("radios", "radio", Vec3(0.5, 0.3, 0.3), Vec3(13.3, -1.0, -0.05), 0.3);
  scene.addMarkerCube(radio, Vec3(13.061, -0.803, 0.717), 0.2);
  const ObjectId rope =
      box("climbing_rope", "helmet", Vec3(0.6, 0.15, 0.1), Vec3(9.732, 1.434, -0.15), 0.819);
  scene.addMarkerCube(rope, Vec3(9.736, 1.382, 0.452), 0.2);
  // Unlabelled props (no markers in the original).
  const std::vector<Vec3> helmets = {{11.10, -2.60, 0.88}, {10.69, -2.91, 0.80},
                                     {9.78, -5.95, -0.1},  {10.50, -5.20, 1.13},
                                     {10.49, -4.46, -0.1}, {13.40, 8.94, -0.1}};
  for (std::size_t i = 0; i < helmets.size(); ++i) {
    box("caving_helmet_" + std::to_string(i + 1), "", Vec3(0.3, 0.25, 0.2), helmets[i], 0.0);
  }
  box("backpack", "", Vec3(0.35, 0.25, 0.5), Vec3(19.78, -1.01, 0.05), 0.0);
  box("rescue_randy_extra", "", Vec3(0.5, 0.5, 0.6), Vec3(12.85, -13.78, 0.1), 0.0);
  box("cone_1", "", Vec3(0.15, 0.15, 0.25), Vec3(12.38, 2.90, -0.075), 0.0, false);
  box("cone_2", "", Vec3(0.15, 0.15, 0.25), Vec3(12.14, 3.24, -0.075), 0.0, false);
  box("base_station", "", Vec3(1.2, 1.2, 1.4), Vec3(-6.4, 0.0, 0.5), 0.0);
  return scene;
}

// ---------------------------------------------------------------------------------------------

}  // namespace stem::sim
