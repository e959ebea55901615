// `stem run`: one simulated search mission, end to end.
//   stem run                                  built-in earthquake scene, method stem, seed 0
//   stem run --scene cave --method fuel-complete --seed 3 --out out/cave
//   stem run --scene world.sdf --search-path models --label-map labels.yaml --time-limit 300

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>

#include "command.h"
#include "mission_output.h"
#include "stem/core/error.h"
#include "stem/mission/episode_recorder.h"
#include "stem/mission/mission.h"
#include "stem/planner/planner_config.h"
#include "stem/semantics/priority_table.h"
#include "stem/sim/scene_loader.h"

namespace stem::app {
namespace {

struct RunOptions {
  std::string scene = "earthquake";
  std::string method = "stem";
  std::uint64_t seed = 0;
  std::string config;
  std::string priorities;
  std::string out = "out/run";
  double time_limit_s = 0.0;
  bool stop_on_target = false;
  bool no_target = false;
  bool quiet = false;
  std::vector<std::string> search_path;
  std::string label_map;
  bool strict = false;
  bool record = false;
};

/// The priority table of a scene: --priorities (a built-in table name or a YAML file), else the
/// built-in table of the scene family (cave* -> cave, otherwise earthquake).
semantics::PriorityTable priorityTableFor(const RunOptions& o, const sim::Scene& scene) {
  return semantics::PriorityTable::fromNameOrFile(o.priorities, scene.labels(), scene.name);
}

std::string fmt(double v, int precision = 1) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

int run(const RunOptions& o) {
  sim::SceneLoadOptions load;
  load.search_path = o.search_path;
  load.label_map_file = o.label_map;
  load.strict = o.strict;
  sim::SceneLoadReport report;
  const sim::Scene scene = sim::loadScene(o.scene, load, &report);
  for (const auto& w : report.warnings) std::cerr << "warning: " << w << "\n";

  planner::PlannerConfig config = planner::loadMethod(o.method, scene.name);
  if (!o.config.empty()) {
    planner::applyOverridesFile(config, o.config, scene.name);
    config.validate();
  }
  mission::MissionOptions options;
  options.seed = o.seed;
  options.time_limit_s = o.time_limit_s;
  options.stop_on_target = o.stop_on_target;
  options.exploration_only = o.no_target;
  config.loop.stop_on_target = config.loop.stop_on_target || o.stop_on_target;
  if (!o.quiet) {
    options.progress = [last = -1.0](const mission::MissionProgress& p) mutable {
      if (p.t_s - last < 1.0 - 1e-9) return;
      last = p.t_s;
      std::fprintf(stderr,
                   "\r  t %6.1f s | explored %5.1f%% | clusters %4d | nodes %3d | target %s  ",
                   p.t_s, 100.0 * p.explored_fraction, p.clusters, p.nodes,
                   p.target_found ? "FOUND" : "not yet");
      std::fflush(stderr);
    };
  }
  std::unique_ptr<mission::EpisodeRecorder> recorder;
  if (o.record) {
    recorder = std::make_unique<mission::EpisodeRecorder>(o.out + "/record");
    options.observer = recorder->observer();
  }
  mission::Mission mission(scene, config, priorityTableFor(o, scene), options);
  if (!o.quiet) {
    std::cerr << "stem run: scene " << scene.name << ", method " << config.method << ", seed "
              << o.seed << ", time limit " << mission.result().time_limit_s << " s\n";
  }
  const mission::MissionResult& r = mission.run();
  if (!o.quiet) std::cerr << "\n";
  writeMissionOutputs(mission, o.out);
  if (recorder) recorder->finish(mission);

  std::cout << "scene " << r.scene << " | method " << r.method << " | seed " << r.seed << "\n"
            << "  target found:          "
            << (r.exploration_only ? std::string("-- (exploration only: no target)")
                : r.target_found   ? "yes, t* = " + fmt(*r.time_to_target_s) + " s"
                                   : std::string("no"))
            << "\n"
            << "  exploration complete:  " << (r.exploration_complete ? "yes" : "no")
            << ", t_f = " << fmt(r.exploration_time_s) << " s, explored "
            << fmt(100 * r.explored_fraction) << "% of the box\n"
            << "  path length:           " << fmt(r.path_length_m, 2) << " m\n"
            << "  collisions:            " << r.collisions
            << ", limit violations: " << r.limit_violations << "\n"
            << "  planning [ms]:         median " << fmt(r.planning.median_ms, 2) << ", p95 "
            << fmt(r.planning.p95_ms, 2) << ", max " << fmt(r.planning.max_ms, 2) << " over "
            << r.planning_iterations << " iterations\n";
  for (const auto& [stage, s] : r.stages) {
    std::cout << "    " << std::left << std::setw(10) << stage << " median " << fmt(s.median_ms, 2)
              << ", p95 " << fmt(s.p95_ms, 2) << ", max " << fmt(s.max_ms, 2) << "\n";
  }
  std::cout << "  simulated " << fmt(r.exploration_time_s) << " s in " << fmt(r.wall_time_s, 2)
            << " s wall time ("
            << fmt(r.wall_time_s > 0 ? r.exploration_time_s / r.wall_time_s : 0.0)
            << "x real time)\n"
            << "  outputs: " << o.out
            << "/{summary.json,trajectory.csv,timings.csv,explored.csv,topdown.png"
            << (recorder ? ",record/" : "") << "}\n";
  return 0;
}

const CommandRegistration registration{Command{
    "run", "Run one simulated search mission (default: earthquake scene, method stem, seed 0)",
    [](CLI::App& sub) {
      auto o = std::make_shared<RunOptions>();
      sub.add_option("--scene", o->scene,
                     "Built-in scene name or scene file (YAML, SDF, mesh, PCD)")
          ->capture_default_str();
      sub.add_option(
             "--method", o->method,
             "Method: stem, fuel-original, fuel-complete, greedy, tsp, or a method YAML file")
          ->capture_default_str();
      sub.add_option("--seed", o->seed, "Episode seed")->capture_default_str();
      sub.add_option("--config", o->config, "YAML file overriding method parameters");
      sub.add_option("--priorities", o->priorities,
                     "Priority table: earthquake, cave, handcrafted, or a YAML file");
      sub.add_option("--out", o->out, "Output directory")->capture_default_str();
      sub.add_option("--time-limit", o->time_limit_s, "Simulated time limit [s] (0 = 600 s)")
          ->check(CLI::NonNegativeNumber);
      sub.add_flag("--stop-on-target", o->stop_on_target,
                   "End the mission when the target is found");
      sub.add_flag("--no-target", o->no_target,
                   "Explore without a target until exploration is complete or the time limit "
                   "(a scene without a target always runs this way)");
      sub.add_flag("--quiet", o->quiet, "No progress line");
      addSceneFileOptions(sub, o->search_path, o->label_map, o->strict);
      sub.add_flag("--record", o->record,
                   "Also write the per-iteration record for `stem view` (OUT/record/)");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace stem::app
