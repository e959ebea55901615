// `stem scene`: list, inspect, render and export simulator scenes (built-in names or files).
//   stem scene list
//   stem scene info earthquake
//   stem scene render cave --pose 0,0,1,0 --out /tmp/cave.png   (cave.png + cave_depth.png)
//   stem scene render world.sdf --search-path models --out DIR   (DIR/labels.png, DIR/depth.png)
//   stem scene export cave-gen:3 --obj /tmp/cave3.obj

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "command.h"
#include "stem/core/error.h"
#include "stem/sim/export.h"
#include "stem/sim/renderer.h"
#include "stem/sim/scene_analysis.h"
#include "stem/sim/scene_generators.h"
#include "stem/sim/scene_loader.h"

namespace stem::app {
namespace {

struct SceneOptions {
  std::string scene;
  std::vector<std::string> search_path;
  bool strict = false;
  std::string label_map;
  double pcd_voxel_m = 0.1;
  std::string pcd_label;
  std::string pose;  // "x,y,z,yaw"
  std::string out;
  std::string obj;
  int width = 848, height = 480;
  double max_depth_m = 7.0;
  int threads = 1;
  bool oracle = false;
};

sim::Scene load(const SceneOptions& o, bool print_warnings = true) {
  sim::SceneLoadOptions options;
  options.search_path = o.search_path;
  options.strict = o.strict;
  options.label_map_file = o.label_map;
  options.pcd_voxel_m = o.pcd_voxel_m;
  options.pcd_label = o.pcd_label;
  sim::SceneLoadReport report;
  sim::Scene scene = sim::loadScene(o.scene, options, &report);
  if (print_warnings) {
    for (const auto& w : report.warnings) std::cerr << "warning: " << w << "\n";
  }
  return scene;
}

Pose parsePose(const std::string& text, const Pose& fallback) {
  if (text.empty()) return fallback;
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      fail("--pose '", text, "': '", item, "' is not a number (expected x,y,z,yaw in m and rad)");
    }
  }
  if (v.size() != 4) fail("--pose '", text, "': expected 4 comma-separated numbers x,y,z,yaw");
  const Pose pose{Vec3(v[0], v[1], v[2]), v[3]};
  if (!pose.isFinite()) fail("--pose '", text, "': must be finite");
  return pose;
}

int runList() {
  for (const auto& name : sim::builtinSceneNames()) {
    const bool family = name.ends_with("-gen");
    std::cout << std::left << std::setw(16) << name
              << (family ? "procedural family, append :SEED" : "") << "\n";
  }
  std::cout << "Files: .yaml/.yml (docs/scenes.md), .sdf/.world, .obj .ply .stl .dae, .pcd\n";
  return 0;
}

int runInfo(const SceneOptions& o) {
  const sim::Scene scene = load(o);
  std::cout << scene.summary() << "\n";
  std::map<std::string, int> labelled;
  for (const auto& obj : scene.objects()) {
    if (obj.label != kBackground) ++labelled[scene.labels().name(obj.label - 1u)];
  }
  std::cout << "  labels:";
  for (const auto& [label, count] : labelled) std::cout << " " << label << " x" << count;
  std::cout << "\n";
  try {
    scene.validate();
    std::cout << "  valid for an episode: yes\n";
    std::cout << "  target visible from the start: "
              << (sim::isTargetVisibleFrom(scene, scene.start.position_W) ? "yes" : "no") << "\n";
  } catch (const Error& e) {
    std::cout << "  valid for an episode: no (" << e.what() << ")\n";
    return 0;
  }
  if (o.oracle) {
    // The mission's defaults: vehicle radius 0.2 m, D455 camera, 1 % detection, v_max 0.5 m/s.
    const sim::OracleConfig oracle;
    constexpr double kMaxSpeed = 0.5;
    const auto view = sim::oracleTargetView(scene, scene.start.position_W, oracle);
    if (!view) {
      std::cout << "  oracle: no reachable pose detects the target\n";
    } else {
      std::cout << std::fixed << std::setprecision(1) << "  oracle: the shortest flight to a "
                << "detection (the scene known, " << oracle.min_fraction * 100 << " % target "
                << "pixels) is " << view->path_length_m << " m, " << view->path_length_m / kMaxSpeed
                << " s at " << kMaxSpeed << " m/s; first detection from ("
                << view->view.position_W.x() << ", " << view->view.position_W.y() << ", "
                << view->view.position_W.z() << ")\n";
    }
  }
  return 0;
}

int runRender(const SceneOptions& o) {
  if (o.out.empty()) fail("--out is required (a .png file or a directory)");
  const sim::Scene scene = load(o);
  const Pose pose = parsePose(o.pose, scene.start);
  CameraIntrinsics intrinsics;
  if (o.width != intrinsics.width || o.height != intrinsics.height) {
    // Keep the D455 field of view at another resolution.
    const double sx = static_cast<double>(o.width) / intrinsics.width;
    const double sy = static_cast<double>(o.height) / intrinsics.height;
    intrinsics.fx *= sx;
    intrinsics.cx *= sx;
    intrinsics.fy *= sy;
    intrinsics.cy *= sy;
    intrinsics.width = o.width;
    intrinsics.height = o.height;
  }
  sim::RenderConfig config;
  config.threads = o.threads;
  const sim::Renderer renderer(scene, config);
  const Transform T_W_C = pose.toTransform() * cameraMount(Vec3(0.065, 0.0, 0.065));
  const sim::RenderedFrame frame = renderer.render(intrinsics, T_W_C);
  namespace fs = std::filesystem;
  std::string labels_path, depth_path;
  if (o.out.ends_with(".png")) {
    labels_path = o.out;
    depth_path = o.out.substr(0, o.out.size() - 4) + "_depth.png";
  } else {
    fs::create_directories(o.out);
    labels_path = (fs::path(o.out) / "labels.png").string();
    depth_path = (fs::path(o.out) / "depth.png").string();
  }
  sim::writePng(labels_path, intrinsics.width, intrinsics.height, 3,
                sim::labelsToRgb(frame.labels));
  sim::writePng(depth_path, intrinsics.width, intrinsics.height, 1,
                sim::depthToGrey(frame.depth, o.max_depth_m));
  std::cout << "pose " << pose.toString() << "\n";
  std::map<SegmentationValue, std::size_t> counts;
  for (SegmentationValue v : frame.labels.pixels()) {
    if (v != kBackground) ++counts[v];
  }
  for (const auto& [value, count] : counts) {
    std::cout << "  " << std::left << std::setw(12) << scene.labels().name(value - 1u) << std::fixed
              << std::setprecision(4) << static_cast<double>(count) / frame.labels.size()
              << " of the image\n";
  }
  std::cout << "wrote " << labels_path << " and " << depth_path << "\n";
  return 0;
}

int runExport(const SceneOptions& o) {
  if (o.obj.empty()) fail("--obj FILE is required");
  const sim::Scene scene = load(o);
  sim::writeObj(scene, o.obj);
  std::cout << "wrote " << scene.numTriangles() << " triangles to " << o.obj << "\n";
  return 0;
}

void addLoadOptions(CLI::App* app, SceneOptions& o) {
  app->add_option("scene", o.scene, "Built-in scene name (stem scene list) or scene file")
      ->required();
  addSceneFileOptions(*app, o.search_path, o.label_map, o.strict);
  app->add_option("--pcd-voxel", o.pcd_voxel_m, "PCD voxel edge [m]")->capture_default_str();
  app->add_option("--pcd-label", o.pcd_label, "Label of PCD voxels");
}

const CommandRegistration registration{Command{
    "scene", "List, inspect, render and export simulator scenes",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<SceneOptions>();
      sub.require_subcommand(1, 1);
      CLI::App* list = sub.add_subcommand("list", "Built-in scenes and accepted file types");
      CLI::App* info = sub.add_subcommand("info", "Summary of a scene");
      addLoadOptions(info, *o);
      info->add_flag("--oracle", o->oracle,
                     "Also the oracle bound: the shortest flight from the start to a pose that "
                     "detects the target, for a vehicle that knows the scene");
      CLI::App* render = sub.add_subcommand("render", "Render labels and depth from a pose to PNG");
      addLoadOptions(render, *o);
      render->add_option("--pose", o->pose,
                         "x,y,z,yaw of the body [m, rad] (default: the start pose)");
      render
          ->add_option("--out", o->out,
                       "Output .png (labels; depth goes to *_depth.png) or directory")
          ->required();
      render->add_option("--width", o->width, "Image width [px]")->capture_default_str();
      render->add_option("--height", o->height, "Image height [px]")->capture_default_str();
      render->add_option("--max-depth", o->max_depth_m, "Depth shown white [m]")
          ->capture_default_str();
      render->add_option("--threads", o->threads, "Render threads")->capture_default_str();
      CLI::App* exp = sub.add_subcommand("export", "Export the scene's triangles as OBJ");
      addLoadOptions(exp, *o);
      exp->add_option("--obj", o->obj, "Output OBJ file")->required();
      return [o, list, info, render, exp] {
        if (list->parsed()) return runList();
        if (info->parsed()) return runInfo(*o);
        if (render->parsed()) return runRender(*o);
        if (exp->parsed()) return runExport(*o);
        return 1;
      };
    }}};

}  // namespace
}  // namespace stem::app
