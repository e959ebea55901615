// bench_gain: SemanticGain::update (frontier diffusion + semantic viewpoint gains + planner nodes)
// per planning iteration along a recorded flight through the built-in scenes, rendered by the
// simulator (D455 848 x 480, pixel skip 4, 3 m range), with the map, priority map (earthquake /
// cave priority tables) and frontier map updated every frame outside the timed region. Reported per
// iteration: median / p95 / max [ms] of
//   * update_*   : SemanticGain::update as the planner calls it (incremental: local re-diffusion,
//                  gains of changed clusters only),
//   * diffuse_*  : a full diffusion of every frontier voxel in the local region (no caching),
//   * evaluate_* : I(nu) of every viewpoint of every cluster (full re-evaluation, worst case),
// and the growth of the map: medians of update over the first and the last third of the flight
// with the frontier voxel counts then. BM_GainVsMapSize: one steady-state update with a fixed local
// region on synthetic maps whose frontier grows 16x: the cost stays bounded by the region.
//
//   bench_gain --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <string>
#include <vector>

#include "stem/core/camera.h"
#include "stem/core/pose.h"
#include "stem/core/random.h"
#include "stem/core/timer.h"
#include "stem/frontier/frontier_map.h"
#include "stem/gain/semantic_gain.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/priority_grid.h"
#include "stem/perception/priority_cloud.h"
#include "stem/semantics/priority_table.h"
#include "stem/sim/renderer.h"
#include "stem/sim/scene.h"
#include "stem/sim/scene_generators.h"

namespace {

using namespace stem;  // NOLINT: benchmark file

constexpr int kFrames = 90;
constexpr double kStepM = 0.25;

/// Seeded collision-free random walk from the scene's start: straight legs to random free targets
/// (clearance 0.35 m along the leg), kStepM per frame, yaw = travel direction +- 60 deg sweep.
std::vector<Pose> recordFlight(const sim::Scene& scene, std::uint64_t seed) {
  const sim::CollisionChecker collisions(scene);
  Random rng(seed);
  const AlignedBox& box = scene.exploration_box;
  auto legFree = [&](const Vec3& a, const Vec3& b) {
    const int n = static_cast<int>(std::ceil((b - a).norm() / 0.1));
    for (int k = 0; k <= n; ++k) {
      if (collisions.sphereCollides(a + (b - a) * (static_cast<double>(k) / std::max(n, 1)), 0.35))
        return false;
    }
    return true;
  };
  std::vector<Pose> poses;
  Vec3 p = scene.start.position_W;
  double yaw = scene.start.yaw_rad;
  Vec3 target = p;
  for (int f = 0; f < kFrames; ++f) {
    if ((target - p).norm() < 1e-6) {
      for (int attempt = 0; attempt < 500; ++attempt) {
        const double r = rng.uniform(1.0, 4.0);
        const double a = rng.uniform(-kPi, kPi);
        const Vec3 c(
            p.x() + r * std::cos(a), p.y() + r * std::sin(a),
            rng.uniform(std::max(box.min.z() + 0.5, 0.5), std::min(box.max.z() - 0.3, 1.4)));
        if (!box.contains(c) || !legFree(p, c)) continue;
        target = c;
        break;
      }
    }
    const Vec3 d = target - p;
    if (d.norm() > 1e-6) yaw = std::atan2(d.y(), d.x());
    p = d.norm() <= kStepM ? target : Vec3(p + d.normalized() * kStepM);
    poses.push_back(Pose{p, wrapAngle(yaw + (kPi / 3.0) * std::sin(0.6 * f))});
  }
  return poses;
}

/// Thread CPU time [s]: per-iteration quantiles on this shared 2-core machine would otherwise
/// measure preemption (wall-clock p95 shows 4-8 ms scheduler slices when the load is high).
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Samples {
  std::vector<double> ms;
  void add(double v) { ms.push_back(v); }
  double quantile(double q) const {
    if (ms.empty()) return 0.0;
    std::vector<double> s = ms;
    std::sort(s.begin(), s.end());
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(s.size())) - 1);
    return s[std::min(k, s.size() - 1)];
  }
  double median() const { return quantile(0.5); }
  double max() const { return quantile(1.0); }
};

void report(benchmark::State& state, const std::string& name, const Samples& s) {
  state.counters[name + "_med_ms"] = s.median();
  state.counters[name + "_p95_ms"] = s.quantile(0.95);
  state.counters[name + "_max_ms"] = s.max();
}

void BM_FlightGain(benchmark::State& state, const std::string& scene_name,
                   const std::string& table_name) {
  const sim::Scene scene = sim::builtinScene(scene_name);
  const semantics::PriorityTable table = semantics::PriorityTable::builtin(table_name);
  const sim::Renderer renderer(scene);
  const std::vector<Pose> flight = recordFlight(scene, 7);
  const CameraIntrinsics camera;  // D455 848 x 480, 3 m
  for (auto _ : state) {
    map::OccupancyGrid grid(map::OccupancyConfig{}, scene.map_bounds, scene.exploration_box);
    const GridGeometry& g = grid.geometry();
    map::PriorityGrid priorities(map::PriorityConfig{}, g);
    frontier::FrontierConfig fc;
    fc.min_coverage = 1;  // I_min is applied to the semantic gain
    frontier::FrontierMap frontiers(fc, grid);
    gain::SemanticGain semantic({}, g);
    gain::FrontierDiffusion full_diffusion({}, g);
    const gain::ViewpointEvaluator evaluator({});
    const perception::BackProjectionConfig bp =
        perception::BackProjectionConfig::fromOccupancy(grid.config());
    sim::RenderedFrame frame;
    PriorityMask mask;
    map::PriorityCloud cloud;
    std::vector<VoxelAddress> local;
    Samples update, diffuse, evaluate, wall;
    std::vector<double> frontier_counts;
    double iteration_seconds = 0.0;
    std::int64_t viewpoints = 0, nodes = 0, diffused = 0;
    for (const Pose& pose : flight) {
      const Transform T_W_C = pose.toTransform() * cameraMount(Vec3::Zero());
      renderer.render(camera, T_W_C, frame);
      const IndexBox box = grid.integrateDepth(frame.depth, camera, T_W_C);
      table.mask(frame.labels, mask);
      perception::backProjectPriorityMask(frame.depth, mask, camera, T_W_C, bp, cloud);
      priorities.integrate(perception::filterPriorityCloud(cloud, {}), grid);
      frontiers.update(grid, box);

      Stopwatch watch;
      const double cpu0 = threadCpuSeconds();
      semantic.update(priorities, grid, frontiers, pose.position_W);
      const double t = threadCpuSeconds() - cpu0;
      wall.add(watch.elapsedMs());
      iteration_seconds += t;
      update.add(1e3 * t);
      viewpoints += semantic.lastStats().viewpoints_evaluated;
      diffused += semantic.lastStats().voxels_diffused;
      nodes += semantic.lastStats().nodes;
      frontier_counts.push_back(static_cast<double>(frontiers.numFrontierVoxels()));

      // Reference costs without caching.
      const IndexBox region = full_diffusion.localBox(pose.position_W);
      local.clear();
      for (const frontier::FrontierCluster& c : frontiers.clusters()) {
        if (c.index_box.intersected(region).empty()) continue;
        for (VoxelAddress a : c.voxels)
          if (region.contains(g.addressToIndex(a))) local.push_back(a);
      }
      const double cpu1 = threadCpuSeconds();
      full_diffusion.diffuse(priorities, local);
      diffuse.add(1e3 * (threadCpuSeconds() - cpu1));
      const double cpu2 = threadCpuSeconds();
      double sum = 0.0;
      for (const frontier::FrontierCluster& c : frontiers.clusters())
        for (const frontier::Viewpoint& v : c.viewpoints)
          sum += evaluator.gain(v.covered, full_diffusion);
      benchmark::DoNotOptimize(sum);
      evaluate.add(1e3 * (threadCpuSeconds() - cpu2));
    }
    state.SetIterationTime(iteration_seconds / static_cast<double>(flight.size()));
    report(state, "update", update);
    report(state, "diffuse", diffuse);
    report(state, "evaluate", evaluate);
    state.counters["update_wall_med_ms"] = wall.median();
    const std::size_t third = flight.size() / 3;
    Samples first, last;
    for (std::size_t k = 0; k < flight.size(); ++k) {
      if (k < third) first.add(update.ms[k]);
      if (k >= flight.size() - third) last.add(update.ms[k]);
    }
    state.counters["update_first3_med_ms"] = first.median();
    state.counters["update_last3_med_ms"] = last.median();
    state.counters["frontier_vox_at_1/3"] = frontier_counts[third - 1];
    state.counters["frontier_vox_end"] = frontier_counts.back();
    state.counters["known_m3_end"] = grid.knownVolumeM3();
    state.counters["clusters_end"] = static_cast<double>(frontiers.clusters().size());
    const double n = static_cast<double>(flight.size());
    state.counters["vox_diffused/it"] = static_cast<double>(diffused) / n;
    state.counters["vp_evaluated/it"] = static_cast<double>(viewpoints) / n;
    state.counters["nodes/it"] = static_cast<double>(nodes) / n;
  }
}

BENCHMARK_CAPTURE(BM_FlightGain, earthquake, std::string("earthquake"), std::string("earthquake"))
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FlightGain, cave, std::string("cave"), std::string("cave"))
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

/// A corridor map 4 m wide, 1.5 m high and L m long, known free for x < L - 0.5 m, unknown beyond
/// plus an unknown strip along y = 0..0.3 m (a frontier wall the whole length), priorities on
/// scattered wall voxels. The robot sits near x = 2 m; only the local region (3.5 m) is
/// re-diffused.
void BM_GainVsMapSize(benchmark::State& state) {
  const double length = static_cast<double>(state.range(0));
  const AlignedBox map{Vec3(0, 0, 0), Vec3(length, 4.0, 1.5)};
  map::OccupancyGrid grid(map::OccupancyConfig{}, map, map);
  const GridGeometry& g = grid.geometry();
  map::PriorityGrid priorities(map::PriorityConfig{}, g);
  Random rng(5);
  for (int x = 0; x < g.dims().x(); ++x)
    for (int y = 3; y < g.dims().y(); ++y)
      for (int z = 0; z < g.dims().z(); ++z) {
        if (x >= g.dims().x() - 5) continue;
        if (y == g.dims().y() - 1 || z == 0) {
          grid.setState(Index3(x, y, z), map::VoxelState::kOccupied);
          if (rng.bernoulli(0.05)) {
            priorities.setPriority(Index3(x, y, z), static_cast<float>(rng.uniformInt(1, 8)));
          }
        } else {
          grid.setState(Index3(x, y, z), map::VoxelState::kFree);
        }
      }
  frontier::FrontierConfig fc;
  fc.min_coverage = 1;
  frontier::FrontierMap frontiers(fc, grid);
  frontiers.updateAll(grid);
  gain::SemanticGain semantic({}, g);
  const Vec3 robot(2.0, 2.0, 0.75);
  semantic.update(priorities, grid, frontiers, robot);  // first sight: every cluster is new
  int flip = 0;
  for (auto _ : state) {
    // A priority near the robot changes every iteration (as when an object is being observed).
    state.PauseTiming();
    priorities.setPriority(Index3(20, 3, 7), (flip++ % 2) == 0 ? 8.0f : 2.0f);
    state.ResumeTiming();
    benchmark::DoNotOptimize(semantic.update(priorities, grid, frontiers, robot).data());
  }
  state.counters["frontier_vox"] = static_cast<double>(frontiers.numFrontierVoxels());
  state.counters["clusters"] = static_cast<double>(frontiers.clusters().size());
  state.counters["vox_diffused"] = static_cast<double>(semantic.lastStats().voxels_diffused);
  state.counters["clusters_reeval"] =
      static_cast<double>(semantic.lastStats().clusters_reevaluated);
}
BENCHMARK(BM_GainVsMapSize)
    ->Arg(8)
    ->Arg(16)
    ->Arg(32)
    ->Arg(64)
    ->Arg(128)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
