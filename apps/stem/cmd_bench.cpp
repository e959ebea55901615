// `stem bench`: the paper's comparison and ablation protocols (docs/bench.md).
//   stem bench --preset paper-comparison --jobs 2 --out out/bench/comparison
//   stem bench --scenes earthquake,cave --methods fuel-original,fuel-complete,stem --trials 20
//   stem bench --preset paper --shard 3/8 --out out/bench/shard3     (one job of an array)
//   stem bench --scenes world.sdf --methods stem --search-path models --label-map labels.yaml
//   stem bench merge --out out/bench/paper out/bench/shard*

#include <iostream>
#include <memory>

#include "bench_runner.h"
#include "command.h"
#include "stem/core/error.h"

namespace stem::app {
namespace {

struct BenchOptions {
  std::string preset;
  std::vector<std::string> scenes;
  std::vector<std::string> methods;
  int trials = 0;
  std::uint64_t seed = 0;
  double time_limit_s = -1.0;
  double start_disc_m = -1.0;
  double start_yaw_rad = -1.0;
  double depth_noise = -1.0;
  double missed_detection = -1.0;
  std::vector<std::string> faults;
  std::vector<std::string> search_path;
  std::string label_map;
  bool stop_on_target = false;
  bool no_target = false;
  std::string out;
  int jobs = 1;
  std::string shard = "1/1";
  int max_episodes = 0;
  bool quiet = false;
  bool episode_outputs = false;
  bool record = false;
  bool no_plots = false;
  bool seed_given = false;
  // merge
  std::vector<std::string> merge_inputs;
  std::string merge_out;
};

bench::BenchConfig configFrom(const BenchOptions& o) {
  bench::BenchConfig c;
  if (!o.preset.empty()) {
    c = bench::presetConfig(o.preset);
  } else if (o.scenes.empty() || o.methods.empty()) {
    fail(
        "give --preset (",
        [] {
          std::string s;
          for (const auto& n : bench::presetNames()) s += (s.empty() ? "" : ", ") + n;
          return s;
        }(),
        ") or both --scenes and --methods");
  }
  if (!o.scenes.empty()) c.scenes = o.scenes;
  if (!o.methods.empty()) c.methods = o.methods;
  if (o.trials > 0) c.trials = o.trials;
  if (o.seed_given) c.base_seed = o.seed;
  if (o.time_limit_s >= 0) c.time_limit_s = o.time_limit_s;
  if (o.start_disc_m >= 0) c.start_disc_radius_m = o.start_disc_m;
  if (o.start_yaw_rad >= 0) c.start_yaw_range_rad = o.start_yaw_rad;
  if (o.depth_noise >= 0) c.depth_noise_std_per_m2 = o.depth_noise;
  if (o.missed_detection >= 0) c.missed_detection_probability = o.missed_detection;
  if (!o.faults.empty()) c.faults = o.faults;
  c.search_path = o.search_path;
  c.label_map = o.label_map;
  c.stop_on_target = c.stop_on_target || o.stop_on_target;
  c.no_target = c.no_target || o.no_target;
  return c;
}

int runCommand(const BenchOptions& o) {
  const bench::BenchConfig config = configFrom(o);
  bench::RunOptions run;
  run.jobs = o.jobs;
  run.shard = bench::Shard::parse(o.shard);
  run.max_episodes = o.max_episodes;
  run.progress = !o.quiet;
  run.episode_outputs = o.episode_outputs;
  run.record = o.record;
  if (o.record && !o.episode_outputs) fail("--record needs --episode-outputs");
  run.plots = !o.no_plots;
  std::string out = o.out;
  if (out.empty()) {
    out = "out/bench/" + (config.preset.empty() ? std::string("custom") : config.preset);
    if (run.shard.count > 1)
      out += "-shard" + std::to_string(run.shard.index) + "of" + std::to_string(run.shard.count);
  }
  if (!o.quiet) {
    std::cerr << "stem bench: " << config.scenes.size() << " scenes x " << config.methods.size()
              << " methods x ";
    if (!config.faults.empty()) std::cerr << config.faults.size() << " fault levels x ";
    std::cerr << config.trials << " trials";
    if (run.shard.count > 1) std::cerr << ", shard " << run.shard.toString();
    std::cerr << ", " << run.jobs << " jobs -> " << out << "\n";
  }
  const bench::RunStats stats = bench::runBench(config, out, run);
  std::cout << "stem bench: " << stats.run << " episodes run, " << stats.skipped
            << " already done, " << stats.remaining << " remaining of " << stats.total << "\n"
            << "  outputs: " << out << "/{episodes.csv,summary.md,summary.json"
            << (run.plots ? ",trajectories.png,time_to_target.png,explored_volume.png" : "")
            << "}\n";
  return stats.remaining == 0 ? 0 : 1;
}

const CommandRegistration registration{Command{
    "bench",
    "Run the paper's comparison/ablation protocols: scenes x methods x trials, with tables and "
    "plots",
    [](CLI::App& sub) {
      auto o = std::make_shared<BenchOptions>();
      sub.add_option("--preset", o->preset,
                     "paper-comparison, paper-ablation, paper, generalisation, semantic-ablation "
                     "or robustness");
      sub.add_option("--scenes", o->scenes, "Comma-separated scenes (built-in names or files)")
          ->delimiter(',');
      sub.add_option(
             "--methods", o->methods,
             "Comma-separated methods (stem, fuel-original, fuel-complete, greedy, tsp, or files)")
          ->delimiter(',');
      sub.add_option("--trials", o->trials, "Trials per scene and method (preset default: 20)")
          ->check(CLI::PositiveNumber);
      sub.add_option_function<std::uint64_t>(
          "--seed",
          [o](std::uint64_t s) {
            o->seed = s;
            o->seed_given = true;
          },
          "Base seed; trial k uses seed base + k (default 0)");
      sub.add_option("--time-limit", o->time_limit_s,
                     "Simulated time limit per episode [s] (default: per scene, 300 s)")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--start-disc", o->start_disc_m,
                     "Start position perturbation: disc radius [m] (default 0.3)")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--start-yaw", o->start_yaw_rad,
                     "Start yaw perturbation: +- range [rad] (default 0.2)")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--depth-noise", o->depth_noise,
                     "Depth noise std per m^2 of depth (default 0)")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--missed-detection", o->missed_detection,
                     "Per-frame object miss probability (default 0)")
          ->check(CLI::NonNegativeNumber);
      sub.add_option("--faults", o->faults,
                     "Comma-separated sensor-fault levels, each run for every scene, method and "
                     "trial: none, depth-noise, dropout, missed-detection, label-confusion, "
                     "false-positive, pose-noise, all (preset robustness: all eight)")
          ->delimiter(',');
      sub.add_flag("--stop-on-target", o->stop_on_target,
                   "End each episode when the target is found");
      sub.add_flag("--no-target", o->no_target,
                   "Explore without a target: every episode runs until exploration is complete "
                   "or the time limit (scenes without a target always do)");
      sub.add_option("--search-path,--model-path", o->search_path,
                     "Directories for meshes, model:// URIs and includes of scene files "
                     "(repeatable)");
      sub.add_option("--label-map,--labels", o->label_map,
                     "SDF label mapping YAML (docs/scenes.md); a YAML scene's own label_map wins");
      sub.add_option("--out", o->out, "Output directory (default out/bench/<preset>)");
      sub.add_option("--jobs,-j", o->jobs, "Worker threads (one episode each)")
          ->check(CLI::Range(1, 256));
      sub.add_option("--shard", o->shard,
                     "Run only slice i of n of the episode list (1-based, e.g. 2/8)");
      sub.add_option("--max-episodes", o->max_episodes,
                     "Stop after this many episodes (resume later)")
          ->check(CLI::NonNegativeNumber);
      sub.add_flag("--quiet", o->quiet, "No progress bar");
      sub.add_flag("--episode-outputs", o->episode_outputs,
                   "Also write stem run's outputs per episode (runs/<id>/)");
      sub.add_flag("--record", o->record,
                   "With --episode-outputs: also the `stem view` record (runs/<id>/record/)");
      sub.add_flag("--no-plots", o->no_plots, "Skip the PNG plots");

      CLI::App* merge =
          sub.add_subcommand("merge", "Combine bench directories (shards) of one configuration");
      merge->add_option("dirs", o->merge_inputs, "Input bench directories")->required();
      merge->add_option("--out", o->merge_out, "Output directory")->required();
      merge->add_flag("--no-plots", o->no_plots, "Skip the PNG plots");
      return [o, merge] {
        if (merge->parsed()) {
          const int n = bench::mergeBenches(o->merge_inputs, o->merge_out, !o->no_plots);
          std::cout << "stem bench merge: " << n << " episodes in " << o->merge_out << "\n";
          return 0;
        }
        return runCommand(*o);
      };
    }}};

}  // namespace
}  // namespace stem::app
