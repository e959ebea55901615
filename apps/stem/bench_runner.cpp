// Running a bench (episodes on a thread pool, resumable, with progress) and merging bench
// directories (bench_runner.h).

#include "bench_runner.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "bench_common.h"
#include "bench_plots.h"
#include "mission_output.h"
#include "stem/core/error.h"
#include "stem/mission/episode_recorder.h"
#include "stem/mission/mission.h"
#include "stem/planner/planner_config.h"
#include "stem/semantics/priority_table.h"
#include "stem/sim/scene_loader.h"

#ifndef STEM_VERSION
#define STEM_VERSION "unknown"
#endif

namespace stem::app::bench {

using namespace detail;

// ---- running ----

RunStats runBench(const BenchConfig& config, const std::string& directory,
                  const RunOptions& options) {
  config.validate();
  if (options.jobs < 1 || options.jobs > 256)
    fail("--jobs ", options.jobs, ": must be in [1, 256]");
  if (options.max_episodes < 0) fail("--max-episodes must be >= 0");
  const std::vector<Episode> all = episodeList(config);
  const std::vector<Episode> mine = shardOf(all, options.shard);
  const std::optional<Shard> shard =
      options.shard.count > 1 ? std::optional<Shard>(options.shard) : std::nullopt;
  const nlohmann::json manifest = makeManifest(config, shard);

  // Load and check every scene and method before touching the directory.
  std::map<std::string, std::unique_ptr<sim::Scene>> scenes;
  std::map<std::string, std::unique_ptr<semantics::PriorityTable>> tables;
  std::map<std::pair<std::string, std::string>, planner::PlannerConfig> configs;
  sim::SceneLoadOptions load;
  load.search_path = config.search_path;
  load.label_map_file = config.label_map;
  for (const auto& name : config.scenes) {
    sim::SceneLoadReport report;
    try {
      scenes[name] = std::make_unique<sim::Scene>(sim::loadScene(name, load, &report));
    } catch (const Error& e) {
      fail("scene '", name, "': ", e.what());
    }
    for (const auto& w : report.warnings)
      std::fprintf(stderr, "warning: scene %s: %s\n", name.c_str(), w.c_str());
    tables[name] = std::make_unique<semantics::PriorityTable>(
        semantics::PriorityTable::forScene(scenes[name]->name));
    for (const auto& method : config.methods) {
      try {
        configs[{name, method}] = planner::loadMethod(method, scenes[name]->name);
      } catch (const Error& e) {
        fail("method '", method, "' (accepted: ", join(planner::methodNames(), ", "),
             ", or a method YAML file): ", e.what());
      }
    }
  }
  checkDirectory(directory, manifest, true);

  std::error_code ec;
  fs::create_directories(directory + "/episodes", ec);
  if (ec) fail(directory, ": cannot create the output directory: ", ec.message());
  if (!fs::exists(directory + "/manifest.json"))
    writeAtomically(directory + "/manifest.json", manifest.dump(2) + "\n");
  for (const auto& entry : fs::directory_iterator(directory + "/episodes")) {
    if (entry.path().extension() == ".tmp") fs::remove(entry.path(), ec);  // left by a kill
  }

  RunStats stats;
  stats.total = static_cast<int>(mine.size());
  std::vector<Episode> pending;
  for (const auto& e : mine) {
    if (fs::exists(directory + "/episodes/" + e.id() + ".json"))
      ++stats.skipped;
    else
      pending.push_back(e);
  }
  std::size_t to_run = pending.size();
  if (options.max_episodes > 0) to_run = std::min<std::size_t>(to_run, options.max_episodes);

  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::condition_variable changed;
  int finished = 0, running = 0;
  std::exception_ptr error;
  std::string error_episode;

  auto work = [&] {
    while (!stop) {
      const std::size_t k = next++;
      if (k >= to_run) return;
      const Episode& e = pending[k];
      {
        std::lock_guard lock(mutex);
        ++running;
      }
      try {
        const sim::Scene& scene = *scenes.at(e.scene);
        planner::PlannerConfig planner_config = configs.at({e.scene, e.method});
        mission::MissionOptions mo;
        mo.seed = e.seed;
        mo.time_limit_s = config.timeLimitFor(e.scene);
        mo.start_disc_radius_m = config.start_disc_radius_m;
        mo.start_yaw_range_rad = config.start_yaw_range_rad;
        mo.noise.depth_noise_std_per_m2 = config.depth_noise_std_per_m2;
        mo.noise.missed_detection_probability = config.missed_detection_probability;
        if (!e.fault.empty()) {
          const mission::FaultProfile profile = mission::faultProfile(e.fault);
          mo.noise = profile.sensor;
          mo.pose_noise = profile.pose;
        }
        mo.stop_on_target = config.stop_on_target;
        mo.exploration_only = config.no_target;
        planner_config.loop.stop_on_target =
            planner_config.loop.stop_on_target || config.stop_on_target;
        std::unique_ptr<mission::EpisodeRecorder> recorder;
        if (options.episode_outputs && options.record) {
          recorder =
              std::make_unique<mission::EpisodeRecorder>(directory + "/runs/" + e.id() + "/record");
          mo.observer = recorder->observer();
        }
        mission::Mission mission(scene, planner_config, *tables.at(e.scene), mo);
        const mission::MissionResult& r = mission.run();
        if (recorder) recorder->finish(mission);
        nlohmann::json record;
        record["episode"] = {{"id", e.id()},
                             {"scene", e.scene},
                             {"method", e.method},
                             {"trial", e.trial},
                             {"seed", e.seed}};
        if (!e.fault.empty()) record["episode"]["fault"] = e.fault;
        nlohmann::json summary = summaryJson(r);
        summary["trial"] = e.trial;
        if (!e.fault.empty()) summary["fault"] = e.fault;
        record["summary"] = summary;
        nlohmann::json explored = nlohmann::json::array();  // [t_s, known_m3] at 1 s
        double last = -1e9;
        for (const auto& row : r.explored) {
          if (row.t_s - last < 1.0 - 1e-9 && &row != &r.explored.back()) continue;
          last = row.t_s;
          explored.push_back({row.t_s, row.known_m3});
        }
        record["explored"] = explored;
        record["topdown"] =
            e.trial == 0 ? topdownToJson(topdownData(mission)) : nlohmann::json(nullptr);
        if (options.episode_outputs) writeMissionOutputs(mission, directory + "/runs/" + e.id());
        writeAtomically(directory + "/episodes/" + e.id() + ".json", record.dump() + "\n");
        std::lock_guard lock(mutex);
        --running;
        ++finished;
      } catch (...) {
        std::lock_guard lock(mutex);
        --running;
        if (!error) {
          error = std::current_exception();
          error_episode = e.id();
        }
        stop = true;
      }
      changed.notify_all();
    }
  };

  const auto t0 = std::chrono::steady_clock::now();
  // On a terminal the bar is redrawn every second; in a log file (cluster jobs) one line is
  // printed per finished episode.
  const bool tty = ::isatty(::fileno(stderr)) != 0;
  int last_drawn = -1;
  auto draw = [&](bool final_line) {
    if (!tty && finished == last_drawn) return;
    last_drawn = finished;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int done = stats.skipped + finished;
    const int width = 30;
    const int filled = stats.total > 0 ? width * done / stats.total : width;
    const double eta =
        finished > 0 ? elapsed / finished * static_cast<double>(to_run - finished) : -1.0;
    std::fprintf(stderr, "%s  [%s%s] %d/%d episodes%s | %d running | elapsed %s | ETA %s   ",
                 tty ? "\r" : "", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done, stats.total,
                 stats.skipped ? (" (" + std::to_string(stats.skipped) + " resumed)").c_str() : "",
                 running, formatDuration(elapsed).c_str(),
                 finished > 0 ? formatDuration(eta).c_str() : "--");
    if (final_line || !tty) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };

  const int workers =
      static_cast<int>(std::min<std::size_t>(options.jobs, std::max<std::size_t>(to_run, 1)));
  std::vector<std::thread> threads;
  for (int w = 0; w < workers && to_run > 0; ++w) threads.emplace_back(work);
  {
    std::unique_lock lock(mutex);
    while (finished < static_cast<int>(to_run) && !(stop && running == 0)) {
      if (options.progress) draw(false);
      changed.wait_for(lock, std::chrono::seconds(1));
    }
    if (options.progress) draw(true);
  }
  for (auto& t : threads) t.join();
  stats.run = finished;
  stats.remaining = static_cast<int>(pending.size()) - finished;
  writeReports(directory, options.plots);
  if (error) {
    try {
      std::rethrow_exception(error);
    } catch (const Error& e) {
      fail("episode ", error_episode, ": ", e.what(), " (", finished,
           " episodes of this run were saved; rerun the same command to resume)");
    }
  }
  return stats;
}

// ---- merge ----

int mergeBenches(const std::vector<std::string>& inputs, const std::string& out, bool plots) {
  if (inputs.empty()) fail("merge: give at least one input directory");
  std::optional<nlohmann::json> reference;
  std::string reference_dir;
  for (const auto& dir : inputs) {
    if (!fs::is_directory(dir)) fail("merge: ", dir, ": not a directory");
    nlohmann::json m = readManifest(dir);
    if (!reference) {
      reference = m;
      reference_dir = dir;
    } else {
      const std::string diff = manifestDifference(m, *reference, false);
      if (!diff.empty())
        fail("merge: ", dir, " and ", reference_dir, " hold different configurations (", diff, ")");
    }
    if (fs::weakly_canonical(dir) == fs::weakly_canonical(out)) {
      fail("merge: the output directory ", out, " is also an input");
    }
  }
  nlohmann::json manifest = *reference;
  manifest["shard"] = nullptr;
  checkDirectory(out, manifest, false);

  // Collect records first (validating them), then write.
  const std::vector<Episode> all = episodesOfManifest(manifest);
  std::map<std::string, std::pair<std::string, nlohmann::json>> records;  // id -> (text, parsed)
  for (const auto& dir : std::vector<std::string>(inputs)) {
    for (const auto& e : all) {
      const std::string path = dir + "/episodes/" + e.id() + ".json";
      if (!fs::exists(path)) continue;
      std::string text = readText(path);
      nlohmann::json j = readJson(path);
      auto it = records.find(e.id());
      if (it == records.end()) {
        records.emplace(e.id(), std::make_pair(std::move(text), std::move(j)));
        continue;
      }
      std::map<std::string, nlohmann::json> a, b;
      flatten(it->second.second.at("summary"), "", a);
      flatten(j.at("summary"), "", b);
      for (auto& m : {&a, &b}) {
        for (auto k = m->begin(); k != m->end();)
          k = isTimingColumn(k->first) ? m->erase(k) : std::next(k);
      }
      if (a != b)
        fail("merge: episode ", e.id(), " appears in several inputs with different results (", path,
             ")");
    }
  }
  std::error_code ec;
  fs::create_directories(out + "/episodes", ec);
  if (ec) fail(out, ": cannot create the output directory: ", ec.message());
  if (!fs::exists(out + "/manifest.json"))
    writeAtomically(out + "/manifest.json", manifest.dump(2) + "\n");
  for (const auto& [id, record] : records) {
    const std::string path = out + "/episodes/" + id + ".json";
    if (!fs::exists(path)) writeAtomically(path, record.first);
  }
  writeReports(out, plots);
  return static_cast<int>(loadEpisodeRecords(out).size());
}

}  // namespace stem::app::bench
