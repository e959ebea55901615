// bench_map: depth integration of 848 x 480 frames of a cluttered analytic scene into stem's
// map::OccupancyGrid versus OctoMap's insertPointCloud (same frames, resolution and max range),
// with the OctoMap / stem time ratio printed at the end of the run (from the medians when there
// are repetitions).
//
//   bench_map --benchmark_repetitions=5

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "map/analytic_scene.h"
#include "stem/core/random.h"
#include "stem/map/occupancy_grid.h"
#include "stem/map/raycast.h"

namespace {

using stem::AlignedBox;
using stem::CameraIntrinsics;
using stem::DepthImage;
using stem::Index3;
using stem::Transform;
using stem::Vec3;
using stem::map::OccupancyConfig;
using stem::map::OccupancyGrid;

constexpr int kFrames = 8;
constexpr double kResolution = 0.1;
constexpr double kMaxRange = 3.0;

struct Dataset {
  CameraIntrinsics intrinsics;
  AlignedBox map_bounds{Vec3(-5.5, -5.5, -0.5), Vec3(5.5, 5.5, 3.5)};
  std::vector<Transform> poses;
  std::vector<DepthImage> depths;
};

/// A 10 x 10 x 3 m room with 60 random boxes; 8 camera poses in free space. Fixed seed.
const Dataset& dataset() {
  static const Dataset data = [] {
    Dataset d;
    stem::Random random(2024);
    stem::test::AnalyticScene scene;
    scene.room = AlignedBox{Vec3(-5, -5, 0), Vec3(5, 5, 3)};
    for (int i = 0; i < 60; ++i) {
      const Vec3 c(random.uniform(-4.5, 4.5), random.uniform(-4.5, 4.5), random.uniform(0.0, 2.5));
      const Vec3 h(random.uniform(0.1, 0.6), random.uniform(0.1, 0.6), random.uniform(0.1, 0.8));
      scene.solids.push_back(AlignedBox{c - h, c + h});
    }
    while (static_cast<int>(d.poses.size()) < kFrames) {
      const Vec3 p(random.uniform(-4, 4), random.uniform(-4, 4), random.uniform(0.8, 1.6));
      bool inside = false;
      for (const AlignedBox& b : scene.solids) {
        inside = inside || ((p.array() > b.min.array() - 0.3).all() &&
                            (p.array() < b.max.array() + 0.3).all());
      }
      if (inside) continue;
      d.poses.push_back(stem::test::levelCamera(p, random.uniform(-stem::kPi, stem::kPi)));
      d.depths.push_back(scene.render(d.intrinsics, d.poses.back()));
    }
    return d;
  }();
  return data;
}

map::OccupancyConfig stemConfig(int skip, bool deduplicate) {
  map::OccupancyConfig config;
  config.resolution_m = kResolution;
  config.max_ray_length_m = kMaxRange;
  config.pixel_skip = skip;
  config.deduplicate_rays = deduplicate;
  return config;
}

void runStem(benchmark::State& state, bool deduplicate) {
  const Dataset& d = dataset();
  const int skip = static_cast<int>(state.range(0));
  map::OccupancyGrid grid(stemConfig(skip, deduplicate), d.map_bounds, d.map_bounds);
  std::int64_t steps = 0;
  std::int64_t rays = 0;
  std::size_t frame = 0;
  for (auto _ : state) {
    const stem::IndexBox box = grid.integrateDepth(d.depths[frame], d.intrinsics, d.poses[frame]);
    benchmark::DoNotOptimize(box);
    steps += grid.lastIntegrationStats().voxel_steps;
    rays += grid.lastIntegrationStats().rays_cast;
    frame = (frame + 1) % d.depths.size();
  }
  state.counters["voxel_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["rays_per_frame"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kAvgIterations);
  state.counters["known_voxels"] = static_cast<double>(grid.explorationCounts().known);
}

void BM_StemIntegrate(benchmark::State& state) { runStem(state, true); }
void BM_StemIntegrateNoDedup(benchmark::State& state) { runStem(state, false); }

/// The same sampled pixels as stem (same skip, border margin and min depth) as an OctoMap point
/// cloud; pixels without a return or beyond the range become points beyond max range, which
/// OctoMap integrates as free space up to maxrange (stem's rule). Built before timing.
std::vector<octomap::Pointcloud> octomapClouds(int skip) {
  const Dataset& d = dataset();
  const map::OccupancyConfig config = stemConfig(skip, true);
  std::vector<octomap::Pointcloud> clouds(d.depths.size());
  for (std::size_t f = 0; f < d.depths.size(); ++f) {
    const DepthImage& depth = d.depths[f];
    const int m = config.border_margin_px;
    for (int v = m; v < depth.height() - m; v += skip) {
      for (int u = m; u < depth.width() - m; u += skip) {
        const float z = depth.at(u, v);
        const Vec3 ray = d.intrinsics.pixelRay(u, v);
        Vec3 p_C;
        if (z == 0.0f) {
          p_C = ray * (2.0 * kMaxRange / ray.norm());
        } else if (z < config.min_depth_m) {
          continue;
        } else {
          p_C = ray * static_cast<double>(z);
        }
        const Vec3 p_W = d.poses[f] * p_C;
        clouds[f].push_back(static_cast<float>(p_W.x()), static_cast<float>(p_W.y()),
                            static_cast<float>(p_W.z()));
      }
    }
  }
  return clouds;
}

void runOctomap(benchmark::State& state, bool discretize) {
  const Dataset& d = dataset();
  const int skip = static_cast<int>(state.range(0));
  const std::vector<octomap::Pointcloud> clouds = octomapClouds(skip);
  octomap::OcTree tree(kResolution);
  std::size_t frame = 0;
  for (auto _ : state) {
    const Vec3 o = d.poses[frame].translation();
    tree.insertPointCloud(clouds[frame],
                          octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                           static_cast<float>(o.z())),
                          kMaxRange, /*lazy_eval=*/false, discretize);
    frame = (frame + 1) % clouds.size();
  }
  state.counters["points_per_frame"] = static_cast<double>(clouds[0].size());
  state.counters["leaf_nodes"] = static_cast<double>(tree.getNumLeafNodes());
}

void BM_OctomapInsertPointCloud(benchmark::State& state) { runOctomap(state, false); }
/// OctoMap's own end-point de-duplication (one ray per end voxel), the analogue of stem's default.
void BM_OctomapInsertPointCloudDiscretized(benchmark::State& state) { runOctomap(state, true); }

/// Pure traversal kernel: random 3 m rays at 0.1 m (about 30-50 voxels each), no memory access.
void BM_VoxelTraversal(benchmark::State& state) {
  stem::Random random(7);
  std::vector<std::pair<Vec3, Vec3>> rays;
  for (int i = 0; i < 4096; ++i) {
    const Vec3 a(random.uniform(0, 100), random.uniform(0, 100), random.uniform(0, 40));
    const Vec3 dir = Vec3(random.normal(), random.normal(), random.normal()).normalized();
    rays.emplace_back(a, a + dir * 30.0);
  }
  std::int64_t steps = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    stem::map::VoxelRayIterator it(rays[k].first, rays[k].second);
    int sum = 0;
    for (; !it.done(); it.next()) sum += it.index().x();
    benchmark::DoNotOptimize(sum);
    steps += it.remaining() == 0 ? 0 : 1;
    k = (k + 1) & 4095;
  }
  std::int64_t total = 0;
  for (const auto& [a, b] : rays) {
    total += (Index3(b.array().floor().cast<int>()) - Index3(a.array().floor().cast<int>()))
                 .cwiseAbs()
                 .sum() +
             1;
  }
  state.counters["voxel_steps_per_s"] = benchmark::Counter(
      static_cast<double>(total) * static_cast<double>(state.iterations()) / 4096.0,
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VoxelTraversal);

BENCHMARK(BM_StemIntegrate)->ArgName("skip")->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StemIntegrateNoDedup)->ArgName("skip")->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OctomapInsertPointCloud)
    ->ArgName("skip")
    ->Arg(1)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OctomapInsertPointCloudDiscretized)
    ->ArgName("skip")
    ->Arg(1)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond);

/// Console output plus, at the end, the OctoMap / stem ratio of the median (or single) times.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.aggregate_name == "median" || (run.aggregate_name.empty() && run.repetitions <= 1)) {
        times_ms_[run.run_name.str()] = {run.GetAdjustedRealTime(), run.GetAdjustedCPUTime()};
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nms per frame (medians when repeated) and OctoMap / stem ratio:\n");
    const std::pair<const char*, const char*> pairs[] = {
        {"BM_StemIntegrate", "BM_OctomapInsertPointCloud"},
        {"BM_StemIntegrateNoDedup", "BM_OctomapInsertPointCloud"},
        {"BM_StemIntegrate", "BM_OctomapInsertPointCloudDiscretized"},
    };
    for (const char* skip : {"1", "4"}) {
      const std::string s = std::string("/skip:") + skip;
      for (const auto& [stem_name, octomap_name] : pairs) {
        const auto stem_it = times_ms_.find(stem_name + s);
        const auto octo_it = times_ms_.find(octomap_name + s);
        if (stem_it == times_ms_.end() || octo_it == times_ms_.end()) continue;
        const Times& st = stem_it->second;
        const Times& ot = octo_it->second;
        std::printf(
            "  skip %s %-24s vs %-38s cpu %7.3f / %8.3f ms = %5.1fx | real %7.3f / %8.3f ms = "
            "%5.1fx\n",
            skip, stem_name, octomap_name, st.cpu_ms, ot.cpu_ms, ot.cpu_ms / st.cpu_ms, st.real_ms,
            ot.real_ms, ot.real_ms / st.real_ms);
      }
    }
  }

 private:
  struct Times {
    double real_ms = 0.0;
    double cpu_ms = 0.0;
  };
  std::map<std::string, Times> times_ms_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  dataset();  // render the frames before any timing
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
