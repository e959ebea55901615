// Reports of a bench directory: episodes.csv, summary.md and summary.json, and the plots
// (bench_runner.h).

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
#include "bench_runner.h"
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

// ---- reports ----

std::vector<nlohmann::json> loadEpisodeRecords(const std::string& directory) {
  const nlohmann::json manifest = readManifest(directory);
  std::vector<nlohmann::json> out;
  for (const auto& e : episodesOfManifest(manifest)) {
    const std::string path = directory + "/episodes/" + e.id() + ".json";
    if (fs::exists(path)) out.push_back(readJson(path));
  }
  return out;
}

void writeReports(const std::string& directory, bool plots) {
  const nlohmann::json manifest = readManifest(directory);
  const BenchConfig config = BenchConfig::fromJson(manifest.at("config"));
  const std::vector<nlohmann::json> records = loadEpisodeRecords(directory);
  const std::size_t expected =
      (manifest.at("shard").is_null()
           ? episodeList(config)
           : shardOf(episodeList(config), Shard::parse(manifest.at("shard"))))
          .size();

  // episodes.csv: scene, method, trial, seed, then the other summary.json keys (flattened with
  // '.').
  {
    std::vector<std::map<std::string, nlohmann::json>> rows;
    std::set<std::string> keys;
    for (const auto& r : records) {
      rows.emplace_back();
      flatten(r.at("summary"), "", rows.back());
      for (const auto& [k, v] : rows.back()) keys.insert(k);
    }
    std::vector<std::string> columns = {"scene", "method", "trial", "seed"};
    if (!config.faults.empty()) columns.insert(columns.begin() + 2, "fault");
    for (const auto& k : keys) {
      if (std::find(columns.begin(), columns.end(), k) == columns.end()) columns.push_back(k);
    }
    std::ostringstream csv;
    csv << join(columns) << "\n";
    for (const auto& row : rows) {
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const auto it = row.find(columns[c]);
        csv << (c ? "," : "") << (it == row.end() ? std::string() : csvCell(it->second));
      }
      csv << "\n";
    }
    writeAtomically(directory + "/episodes.csv", csv.str());
  }

  // Groups in configuration order.
  std::vector<Group> groups;
  const std::vector<std::string> fault_levels =
      config.faults.empty() ? std::vector<std::string>{""} : config.faults;
  for (const auto& s : config.scenes) {
    for (const auto& m : config.methods) {
      for (const auto& f : fault_levels) {
        Group g;
        g.scene = s;
        g.method = m;
        g.fault = f;
        groups.push_back(std::move(g));
      }
    }
  }
  for (const auto& r : records) {
    const auto& e = r.at("episode");
    const auto& s = r.at("summary");
    const std::string fault = e.value("fault", std::string());
    for (auto& g : groups) {
      if (g.scene != e.at("scene") || g.method != e.at("method") || g.fault != fault) continue;
      ++g.episodes;
      if (!s.value("exploration_only", false)) ++g.searched;
      if (s.at("target_found").get<bool>()) {
        ++g.found;
        g.t_star.push_back(s.at("time_to_target_s"));
      }
      if (s.at("exploration_complete").get<bool>()) ++g.complete;
      g.t_f.push_back(s.at("exploration_time_s"));
      g.explored.push_back(s.at("explored_fraction"));
      g.path.push_back(s.at("path_length_m"));
      g.collisions += s.at("collisions").get<int>();
      g.violations += s.value("limit_violations", 0);
    }
  }

  // summary.json
  {
    nlohmann::json j;
    j["config"] = manifest.at("config");
    j["shard"] = manifest.at("shard");
    j["episodes_expected"] = expected;
    j["episodes_finished"] = records.size();
    nlohmann::json gs = nlohmann::json::array();
    for (const auto& g : groups) {
      gs.push_back({{"scene", g.scene},
                    {"method", g.method},
                    {"episodes", g.episodes},
                    {"found", g.found},
                    {"success_rate", g.searched ? nlohmann::json(double(g.found) / g.searched)
                                                : nlohmann::json(nullptr)},
                    {"time_to_target_s_mean", numberOrNull(mean(g.t_star))},
                    {"time_to_target_s_std", numberOrNull(stddev(g.t_star))},
                    {"exploration_time_s_mean", numberOrNull(mean(g.t_f))},
                    {"exploration_time_s_std", numberOrNull(stddev(g.t_f))},
                    {"exploration_complete", g.complete},
                    {"explored_fraction_mean", numberOrNull(mean(g.explored))},
                    {"path_length_m_mean", numberOrNull(mean(g.path))},
                    {"collisions", g.collisions},
                    {"limit_violations", g.violations}});
      if (!g.fault.empty()) gs.back()["fault"] = g.fault;
    }
    j["groups"] = gs;
    writeAtomically(directory + "/summary.json", j.dump(2) + "\n");
  }

  // summary.md
  {
    std::ostringstream md;
    md << "# stem bench" << (config.preset.empty() ? "" : ": " + config.preset) << "\n\n";
    md << "- scenes: " << join(config.scenes, ", ") << "\n- methods: " << join(config.methods, ", ")
       << "\n- trials: " << config.trials << " (seeds " << config.base_seed << " ... "
       << config.base_seed + config.trials - 1 << ")\n";
    md << "- time limit [s]: ";
    for (std::size_t i = 0; i < config.scenes.size(); ++i) {
      md << (i ? ", " : "") << config.scenes[i] << " " << config.timeLimitFor(config.scenes[i]);
    }
    md << "\n- start pose: uniform in a disc of " << config.start_disc_radius_m
       << " m around the scene's start, yaw +- " << config.start_yaw_range_rad << " rad\n";
    if (config.faults.empty()) {
      md << "- sensor noise: depth " << config.depth_noise_std_per_m2
         << " m/m^2, missed detections " << config.missed_detection_probability << "\n";
    } else {
      md << "- sensor faults (each from its own stream of the episode seed):\n";
      for (const auto& f : config.faults) {
        md << "  - " << f << ": " << mission::faultProfile(f).description << "\n";
      }
    }
    md << "- episodes: " << records.size() << " of " << expected << " finished"
       << (records.size() < expected ? " (INCOMPLETE: resume with the same command)" : "")
       << "\n\n";
    md << "Success % = target found within the time limit; t* = mean +- std (sample) over the "
          "successful episodes; t_f = exploration time (exploration complete, else the end of the "
          "episode) over all episodes.\n\n";
    if (std::any_of(groups.begin(), groups.end(),
                    [](const Group& g) { return g.searched < g.episodes; })) {
      md << "Exploration-only episodes (`--no-target`, or a scene without a target) have no "
            "success or t*: they count for t_f, Complete, Explored and Path only.\n\n";
    }
    const bool by_fault = !config.faults.empty();
    auto table = [&](const std::string& title, const std::vector<std::string>& methods) {
      md << "## " << title << "\n\n"
         << "| Env | Method | " << (by_fault ? "Faults | " : "")
         << "Episodes | Success % | Time t* (s) | Time t_f (s) | Complete | "
            "Explored | Path (m) | Collisions | Limit violations |\n"
         << "|---|---|" << (by_fault ? "---|" : "")
         << "---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
      for (const auto& scene : config.scenes) {
        for (const auto& method : methods) {
          for (const auto& g : groups) {
            if (g.scene != scene || g.method != method) continue;
            std::ostringstream explored;
            explored << std::fixed << std::setprecision(1) << 100.0 * mean(g.explored) << "%";
            std::ostringstream path;
            path << std::fixed << std::setprecision(1) << mean(g.path);
            md << "| " << scene << " | " << method << " | "
               << (by_fault ? g.fault + " | " : std::string()) << g.episodes << " | "
               << percent(g.found, g.searched) << " | " << meanStd(g.t_star) << " | "
               << meanStd(g.t_f) << " | " << percent(g.complete, g.episodes) << " | "
               << (g.episodes ? explored.str() : "--") << " | " << (g.episodes ? path.str() : "--")
               << " | " << g.collisions << " | " << g.violations << " |\n";
          }
        }
      }
      md << "\n";
    };
    auto has = [&](const std::vector<std::string>& wanted) {
      return std::all_of(wanted.begin(), wanted.end(), [&](const std::string& m) {
        return std::find(config.methods.begin(), config.methods.end(), m) != config.methods.end();
      });
    };
    const std::vector<std::string> comparison = {"fuel-original", "fuel-complete", "stem"};
    const std::vector<std::string> ablation = {"greedy", "tsp", "stem"};
    if (has(comparison)) table("Comparison study with baselines", comparison);
    if (has(ablation)) table("Planner ablation", ablation);
    std::set<std::string> covered;
    if (has(comparison)) covered.insert(comparison.begin(), comparison.end());
    if (has(ablation)) covered.insert(ablation.begin(), ablation.end());
    if (covered.size() < config.methods.size()) table("All methods", config.methods);
    if (by_fault) {
      // One line per method and fault level over every scene, with the success relative to the
      // fault-free level (issue 14: >= 90 % of it under all faults for stem).
      md << "## Sensor faults (all scenes)\n\n"
         << "| Method | Faults | Episodes | Success % | vs none | Time t* (s) | Contacts | "
            "Limit violations |\n"
         << "|---|---|---:|---:|---:|---:|---:|---:|\n";
      for (const auto& method : config.methods) {
        int base_found = -1, base_episodes = 0;
        for (const auto& fault : config.faults) {
          Group sum;
          sum.method = method;
          sum.fault = fault;
          for (const auto& g : groups) {
            if (g.method != method || g.fault != fault) continue;
            sum.episodes += g.episodes;
            sum.searched += g.searched;
            sum.found += g.found;
            sum.collisions += g.collisions;
            sum.violations += g.violations;
            sum.t_star.insert(sum.t_star.end(), g.t_star.begin(), g.t_star.end());
          }
          if (fault == "none") {
            base_found = sum.found;
            base_episodes = sum.searched;
          }
          std::string relative = "--";
          if (base_found > 0 && base_episodes > 0 && sum.searched > 0) {
            std::ostringstream r;
            r << std::fixed << std::setprecision(0)
              << 100.0 * (double(sum.found) / sum.searched) / (double(base_found) / base_episodes)
              << "%";
            relative = r.str();
          }
          md << "| " << method << " | " << fault << " | " << sum.episodes << " | "
             << percent(sum.found, sum.searched) << " | " << relative << " | "
             << meanStd(sum.t_star) << " | " << sum.collisions << " | " << sum.violations << " |\n";
        }
      }
      md << "\n";
    }
    if (plots) {
      md << "Plots: trajectories.png (trial 0 of every scene and method), time_to_target.png "
            "(fraction of trials that found the target by time t), explored_volume.png (mean "
            "known volume over time).\n";
    }
    writeAtomically(directory + "/summary.md", md.str());
  }

  if (!plots) return;
  // Plots.
  std::vector<PlotScene> plot_scenes;
  for (const auto& scene : config.scenes) {
    PlotScene ps;
    ps.scene = scene;
    ps.time_limit_s = config.timeLimitFor(scene);
    for (const auto& method : config.methods) {
      PlotMethod pm;
      pm.method = method;
      for (const auto& r : records) {
        const auto& e = r.at("episode");
        if (e.at("scene") != scene || e.at("method") != method) continue;
        ++pm.episodes;
        const auto& s = r.at("summary");
        if (s.at("target_found").get<bool>())
          pm.time_to_target_s.push_back(s.at("time_to_target_s"));
        std::vector<std::pair<double, double>> series;
        for (const auto& row : r.at("explored")) series.emplace_back(row.at(0), row.at(1));
        pm.explored_m3.push_back(std::move(series));
        if (!r.at("topdown").is_null()) pm.topdown = topdownFromJson(r.at("topdown"));
      }
      ps.methods.push_back(std::move(pm));
    }
    plot_scenes.push_back(std::move(ps));
  }
  writeTrajectoriesPng(plot_scenes, directory + "/trajectories.png");
  writeTimeToTargetPng(plot_scenes, directory + "/time_to_target.png");
  writeExploredVolumePng(plot_scenes, directory + "/explored_volume.png");
}

}  // namespace stem::app::bench
