// bench_frontier: frontier update + viewpoint sampling per frame along a recorded flight through
// the built-in earthquake and cave scenes (median and p95 ms per frame), the same flight in a map
// 8x larger in volume (the work must stay bounded by the update box), and the incremental
// travel-time matrix over the best viewpoint of every active cluster (docs/benchmarks.md,
// "Frontiers").
//
// Each benchmark replays the whole flight once per iteration; only the measured step is timed
// (manual time), map integration and rendering are excluded.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "frontier/frontier_scenes.h"
#include "stem/core/timer.h"
#include "stem/frontier/frontier_map.h"
#include "stem/planner/travel_time.h"
#include "stem/sim/renderer.h"
#include "stem/sim/scene_generators.h"

namespace {

using namespace stem;

struct Recorded {
  sim::Scene scene;
  std::vector<Pose> poses;
};

/// Flight: a lawn-mower over the exploration box at 1 m height, poses in collision dropped.
Recorded record(const std::string& name, int frames) {
  Recorded r{sim::builtinScene(name), {}};
  const AlignedBox& box = r.scene.exploration_box;
  const Vec3 s = r.scene.start.position_W;
  std::vector<Vec3> waypoints{s};
  if (name == "earthquake") {
    for (const Vec2& xy :
         {Vec2(-4.5, 4.5), Vec2(0, 4.5), Vec2(0, -4.5), Vec2(4.5, -4.5), Vec2(4.5, 4.5)}) {
      waypoints.push_back(Vec3(xy.x(), xy.y(), 1.0));
    }
  } else {
    waypoints.push_back(s + Vec3(0.25 * box.size().x(), 0, 0));
  }
  const sim::CollisionChecker checker(r.scene);
  for (const Pose& p : test::scriptedFlight(waypoints, frames)) {
    if (!checker.sphereCollides(p.position_W, 0.25)) r.poses.push_back(p);
  }
  return r;
}

/// Grows the map bounds by 2 per axis about their centre (8x the volume); the scene, the flight and
/// the exploration box stay the same, so the frontier structure is the same and any extra cost
/// would come from work proportional to the map.
void enlarge(sim::Scene& scene) {
  const Vec3 c = scene.map_bounds.center();
  const Vec3 h = scene.map_bounds.size();
  scene.map_bounds = AlignedBox{c - h, c + h};
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(
      std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

void runFlight(benchmark::State& state, const std::string& name, bool large, bool with_matrix,
               frontier::FrontierConfig config = {}) {
  Recorded rec = record(name, 60);
  if (large) enlarge(rec.scene);
  const CameraIntrinsics camera;   // D455 848 x 480, 3 m
  map::OccupancyConfig occupancy;  // pixel skip 4 (STEM)
  std::vector<double> frontier_ms, matrix_ms;
  std::int64_t voxels = 0;
  double clusters = 0, scanned = 0, rays = 0, candidates = 0;
  for (auto _ : state) {
    test::FlightRecorder recorder(rec.scene, camera, occupancy);
    frontier::FrontierMap map(config, recorder.grid());
    planner::TravelTimeMatrix matrix;
    frontier_ms.clear();
    matrix_ms.clear();
    double total = 0.0;
    for (const Pose& pose : rec.poses) {
      const IndexBox box = recorder.integrate(pose);
      Stopwatch watch;
      map.update(recorder.grid(), box);
      const double ms = watch.elapsedMs();
      frontier_ms.push_back(ms);
      total += ms;
      scanned += static_cast<double>(map.lastStats().scanned_voxels);
      rays += static_cast<double>(map.lastStats().rays_cast);
      candidates += map.lastStats().candidates_admissible;
      if (with_matrix) {
        std::vector<planner::TravelNode> nodes;
        for (const frontier::FrontierCluster& k : map.clusters()) {
          if (k.dormant()) continue;
          const frontier::Viewpoint& v = k.viewpoints.front();
          nodes.push_back({v.id, v.position_W, v.yaw_rad});
        }
        Stopwatch mw;
        matrix.update(recorder.grid(), pose, nodes);
        const double mms = mw.elapsedMs();
        matrix_ms.push_back(mms);
        total += mms;
      }
    }
    voxels = recorder.grid().geometry().numVoxels();
    clusters = static_cast<double>(map.numActiveClusters());
    state.SetIterationTime(total * 1e-3);
  }
  state.counters["frames"] = static_cast<double>(rec.poses.size());
  state.counters["map_voxels"] = static_cast<double>(voxels);
  state.counters["active_clusters_end"] = clusters;
  state.counters["frontier_median_ms"] = percentile(frontier_ms, 0.5);
  state.counters["frontier_p95_ms"] = percentile(frontier_ms, 0.95);
  const double frames =
      std::max<double>(1.0, static_cast<double>(state.iterations() * rec.poses.size()));
  state.counters["scanned_voxels_per_frame"] = scanned / frames;
  state.counters["rays_per_frame"] = rays / frames;
  state.counters["admissible_candidates_per_frame"] = candidates / frames;
  if (with_matrix) {
    state.counters["matrix_median_ms"] = percentile(matrix_ms, 0.5);
    state.counters["matrix_p95_ms"] = percentile(matrix_ms, 0.95);
  }
}

void BM_FrontierEarthquake(benchmark::State& s) { runFlight(s, "earthquake", false, true); }
void BM_FrontierEarthquakeLargeMap(benchmark::State& s) { runFlight(s, "earthquake", true, false); }
void BM_FrontierEarthquakeMeanBearing(benchmark::State& s) {
  frontier::FrontierConfig c;
  c.yaw_rule = frontier::YawRule::kMeanBearing;
  runFlight(s, "earthquake", false, false, c);
}
void BM_FrontierEarthquakeNoDownsampling(benchmark::State& s) {
  frontier::FrontierConfig c;
  c.downsample = false;
  runFlight(s, "earthquake", false, false, c);
}
void BM_FrontierCave(benchmark::State& s) { runFlight(s, "cave", false, true); }
void BM_FrontierCaveLargeMap(benchmark::State& s) { runFlight(s, "cave", true, false); }

BENCHMARK(BM_FrontierEarthquake)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrontierEarthquakeLargeMap)
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrontierEarthquakeMeanBearing)
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrontierEarthquakeNoDownsampling)
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrontierCave)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrontierCaveLargeMap)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
