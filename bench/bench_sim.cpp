// Simulator benchmarks: rays per second of 848 x 480 semantic RGB-D frames on the built-in scenes
// (1 thread and 2 threads = all cores of the project machine), and the speed of a scripted
// episode as a multiple of real time at default episode settings (D455 848 x 480 at 15 Hz).

#include <benchmark/benchmark.h>

#include <chrono>
#include <map>

#include "stem/sim/episode.h"
#include "stem/sim/renderer.h"
#include "stem/sim/scene_generators.h"

namespace {

using namespace stem;
using namespace stem::sim;

const Scene& scene(const std::string& name) {
  static std::map<std::string, Scene> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, builtinScene(name)).first;
  return it->second;
}

/// Poses along a path inside the scene (looking along the first corridor / across the floor).
std::vector<Pose> poses(const std::string& name) {
  if (name == "earthquake") {
    return {{Vec3(-4.5, -4.5, 1.0), 1.57},
            {Vec3(-4.5, -4.5, 1.0), 0.8},
            {Vec3(0.5, -4.0, 1.0), 0.6},
            {Vec3(3.8, -3.0, 1.0), 1.5},
            {Vec3(5.6, -1.2, 1.0), 1.8}};
  }
  if (name == "cave") {
    return {{Vec3(0, 0, 1), 0.0},
            {Vec3(5, 0, 1), 0.0},
            {Vec3(11, 0, 1), -1.57},
            {Vec3(11, -3, 1), -1.57},
            {Vec3(11, 3, 1), 1.57}};
  }
  const Scene& s = scene(name);
  return {s.start, Pose{s.start.position_W, s.start.yaw_rad + 1.0},
          Pose{s.start.position_W, s.start.yaw_rad - 1.0}};
}

void renderFrames(benchmark::State& state, const std::string& name, int threads) {
  const Scene& s = scene(name);
  RenderConfig config;
  config.threads = threads;
  const Renderer renderer(s, config);
  const CameraIntrinsics intrinsics;
  const auto path = poses(name);
  const Transform T_B_C = cameraMount(Vec3(0.065, 0, 0.065));
  RenderedFrame frame;
  std::size_t k = 0;
  for (auto _ : state) {
    renderer.render(intrinsics, path[k++ % path.size()].toTransform() * T_B_C, frame);
    benchmark::DoNotOptimize(frame.depth.data());
  }
  const auto rays = static_cast<std::int64_t>(intrinsics.width) * intrinsics.height;
  state.SetItemsProcessed(state.iterations() * rays);
  state.counters["triangles"] = static_cast<double>(s.numTriangles());
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(state.iterations() * rays),
                                                    benchmark::Counter::kIsRate);
}

void BM_RenderFrame(benchmark::State& state, std::string name) {
  renderFrames(state, name, static_cast<int>(state.range(0)));
}
BENCHMARK_CAPTURE(BM_RenderFrame, earthquake, std::string("earthquake"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_RenderFrame, cave, std::string("cave"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_RenderFrame, cave_gen_0, std::string("cave-gen:0"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_RenderFrame, earthquake_gen_0, std::string("earthquake-gen:0"))
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// Scripted earthquake episode (the route of the episode test) at default settings; range(0) is
/// the render thread count. Reports sim seconds per wall second.
void BM_ScriptedEpisode(benchmark::State& state) {
  const Scene& s = scene("earthquake");
  EpisodeConfig config;
  config.render.threads = static_cast<int>(state.range(0));
  const std::vector<Pose> route = {{Vec3(-4.5, -4.5, 1.0), 0.1},
                                   {Vec3(3.8, -4.0, 1.0), 1.5},
                                   {Vec3(4.0, -1.5, 1.0), 1.5},
                                   {Vec3(5.6, -1.2, 1.0), 1.8}};
  double sim_time = 0, wall = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    Episode episode(s, config);
    const EpisodeMetrics m = episode.run(makeWaypointPlanner(route));
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim_time += m.sim_time_s;
    benchmark::DoNotOptimize(m.path_length_m);
  }
  state.counters["sim_s_per_episode"] = sim_time / static_cast<double>(state.iterations());
  state.counters["real_time_factor"] = sim_time / wall;
}
BENCHMARK(BM_ScriptedEpisode)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

/// The same episode with the camera at 212 x 120 (same field of view) to separate rendering cost.
void BM_ScriptedEpisodeSmallCamera(benchmark::State& state) {
  const Scene& s = scene("earthquake");
  EpisodeConfig config;
  config.intrinsics.width = 212;
  config.intrinsics.height = 120;
  config.intrinsics.fx /= 4;
  config.intrinsics.fy /= 4;
  config.intrinsics.cx /= 4;
  config.intrinsics.cy /= 4;
  const std::vector<Pose> route = {{Vec3(-4.5, -4.5, 1.0), 0.1},
                                   {Vec3(3.8, -4.0, 1.0), 1.5},
                                   {Vec3(4.0, -1.5, 1.0), 1.5},
                                   {Vec3(5.6, -1.2, 1.0), 1.8}};
  double sim_time = 0, wall = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    Episode episode(s, config);
    const EpisodeMetrics m = episode.run(makeWaypointPlanner(route));
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim_time += m.sim_time_s;
  }
  state.counters["real_time_factor"] = sim_time / wall;
}
BENCHMARK(BM_ScriptedEpisodeSmallCamera)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
