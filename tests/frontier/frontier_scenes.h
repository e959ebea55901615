#pragma once
// Scenes and scripted flights for the frontier tests and bench_frontier: an earthquake-like rubble
// room (1.5 m high, pillars and debris, seeded) and a cave-like winding tunnel, rendered with the
// simulator's Embree renderer and integrated into a map::OccupancyGrid frame by frame.

#include <cmath>
#include <memory>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/pose.h"
#include "stem/core/random.h"
#include "stem/map/occupancy_grid.h"
#include "stem/sim/mesh.h"
#include "stem/sim/renderer.h"
#include "stem/sim/scene.h"

namespace stem::test {

inline void addSolid(sim::Scene& scene, sim::ObjectId object, const Vec3& min, const Vec3& max) {
  scene.addMesh(object, sim::makeBox(max - min),
                Transform(Eigen::Translation3d(0.5 * (min + max))));
}

/// Rubble room of size_xy x size_xy x 1.5 m starting at the origin (floor z = 0, ceiling 1.5): four
/// walls, floor, ceiling, a grid of pillars and seeded debris blocks. The map covers the room with
/// a 0.5 m margin; the exploration box is the room's inside.
inline sim::Scene makeRubbleRoom(double size_xy = 8.0, std::uint64_t seed = 7) {
  sim::Scene scene;
  scene.name = "rubble_room";
  const double h = 1.5;
  const double t = 0.2;
  const sim::ObjectId shell = scene.addObject({"shell"});
  addSolid(scene, shell, Vec3(-t, -t, -t), Vec3(size_xy + t, size_xy + t, 0.0));   // floor
  addSolid(scene, shell, Vec3(-t, -t, h), Vec3(size_xy + t, size_xy + t, h + t));  // ceiling
  addSolid(scene, shell, Vec3(-t, -t, 0), Vec3(0, size_xy + t, h));                // walls
  addSolid(scene, shell, Vec3(size_xy, -t, 0), Vec3(size_xy + t, size_xy + t, h));
  addSolid(scene, shell, Vec3(0, -t, 0), Vec3(size_xy, 0, h));
  addSolid(scene, shell, Vec3(0, size_xy, 0), Vec3(size_xy, size_xy + t, h));
  const sim::ObjectId pillars = scene.addObject({"pillars"});
  for (double x = 2.0; x < size_xy - 1.0; x += 3.0) {
    for (double y = 2.0; y < size_xy - 1.0; y += 3.0) {
      addSolid(scene, pillars, Vec3(x, y, 0), Vec3(x + 0.4, y + 0.4, h));
    }
  }
  Random rng(seed);
  const sim::ObjectId debris = scene.addObject({"debris"});
  const int n = static_cast<int>(size_xy * size_xy / 6.0);
  for (int k = 0; k < n; ++k) {
    const double x = rng.uniform(0.5, size_xy - 1.0);
    const double y = rng.uniform(0.5, size_xy - 1.0);
    const double sx = rng.uniform(0.2, 0.6);
    const double sy = rng.uniform(0.2, 0.6);
    const double sz = rng.uniform(0.2, 0.7);
    addSolid(scene, debris, Vec3(x, y, 0), Vec3(x + sx, y + sy, sz));
  }
  scene.map_bounds = {Vec3(-0.5, -0.5, -0.3), Vec3(size_xy + 0.5, size_xy + 0.5, h + 0.3)};
  scene.exploration_box = {Vec3(0, 0, 0), Vec3(size_xy, size_xy, h)};
  scene.start = Pose{Vec3(1.0, 1.0, 0.9), 0.0};
  return scene;
}

/// Cave-like tunnel: a zig-zag corridor 2 m wide and 2 m high carved out of solid walls along x,
/// length `length` m. Exploration box = the bounding box of the corridor.
inline sim::Scene makeTunnel(double length = 12.0) {
  sim::Scene scene;
  scene.name = "tunnel";
  const double w = 2.0;
  const double h = 2.0;
  const sim::ObjectId rock = scene.addObject({"rock"});
  addSolid(scene, rock, Vec3(-0.2, -3.2, -0.2), Vec3(length + 0.2, 3.2, 0.0));
  addSolid(scene, rock, Vec3(-0.2, -3.2, h), Vec3(length + 0.2, 3.2, h + 0.2));
  // Corridor centre line y(x) = 1.2 sin(x / 2); walls made of 0.5 m segments.
  for (double x = 0.0; x < length; x += 0.5) {
    const double yc = 1.2 * std::sin((x + 0.25) / 2.0);
    addSolid(scene, rock, Vec3(x, -3.2, 0), Vec3(x + 0.5, yc - 0.5 * w, h));
    addSolid(scene, rock, Vec3(x, yc + 0.5 * w, 0), Vec3(x + 0.5, 3.2, h));
  }
  addSolid(scene, rock, Vec3(-0.2, -3.2, 0), Vec3(0.0, 3.2, h));
  addSolid(scene, rock, Vec3(length, -3.2, 0), Vec3(length + 0.2, 3.2, h));
  scene.map_bounds = {Vec3(-0.5, -3.5, -0.3), Vec3(length + 0.5, 3.5, h + 0.3)};
  scene.exploration_box = {Vec3(0, -3.0, 0), Vec3(length, 3.0, h)};
  scene.start = Pose{Vec3(0.8, 0.0, 1.0), 0.0};
  return scene;
}

/// Scripted flight: piecewise-linear through `waypoints` (body positions) with `frames` samples,
/// yaw = direction of travel plus a +-60 deg sweep.
inline std::vector<Pose> scriptedFlight(const std::vector<Vec3>& waypoints, int frames) {
  std::vector<Pose> poses;
  double total = 0.0;
  for (std::size_t k = 1; k < waypoints.size(); ++k)
    total += (waypoints[k] - waypoints[k - 1]).norm();
  for (int f = 0; f < frames; ++f) {
    double s = total * f / std::max(1, frames - 1);
    std::size_t k = 1;
    while (k + 1 < waypoints.size() && s > (waypoints[k] - waypoints[k - 1]).norm()) {
      s -= (waypoints[k] - waypoints[k - 1]).norm();
      ++k;
    }
    const Vec3 d = waypoints[k] - waypoints[k - 1];
    const double len = std::max(d.norm(), 1e-9);
    const Vec3 p = waypoints[k - 1] + d * std::min(1.0, s / len);
    const double yaw = std::atan2(d.y(), d.x()) + (kPi / 3.0) * std::sin(0.7 * f);
    poses.push_back(Pose{p, wrapAngle(yaw)});
  }
  return poses;
}

/// A small camera (D455 geometry scaled to width x ~width*0.57) for fast tests.
inline CameraIntrinsics smallCamera(int width = 160) {
  CameraIntrinsics cam;
  const double s = width / 848.0;
  cam.fx *= s;
  cam.fy *= s;
  cam.cx *= s;
  cam.cy *= s;
  cam.width = width;
  cam.height = static_cast<int>(std::round(480 * s));
  return cam;
}

/// Renders and integrates frames of a flight into a grid.
class FlightRecorder {
 public:
  FlightRecorder(const sim::Scene& scene, const CameraIntrinsics& camera,
                 const map::OccupancyConfig& config = smallCameraConfig())
      : renderer_(scene),
        camera_(camera),
        grid_(std::make_unique<map::OccupancyGrid>(config, scene.map_bounds,
                                                   scene.exploration_box)) {}

  static map::OccupancyConfig smallCameraConfig() {
    map::OccupancyConfig c;
    c.pixel_skip = 1;
    c.border_margin_px = 0;
    return c;
  }

  /// Integrates the frame seen from body pose `pose`; returns the update box.
  IndexBox integrate(const Pose& pose) {
    const Transform T_W_C = pose.toTransform() * cameraMount(Vec3::Zero());
    renderer_.render(camera_, T_W_C, frame_);
    return grid_->integrateDepth(frame_.depth, camera_, T_W_C);
  }
  map::OccupancyGrid& grid() { return *grid_; }

 private:
  sim::Renderer renderer_;
  CameraIntrinsics camera_;
  std::unique_ptr<map::OccupancyGrid> grid_;
  sim::RenderedFrame frame_;
};

}  // namespace stem::test
