// Bench configurations: validation and JSON of BenchConfig, the presets, the episode list and its
// shards (bench_runner.h).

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

// ---- config ----

void BenchConfig::validate() const {
  if (scenes.empty()) fail("--scenes is empty (give at least one scene)");
  if (methods.empty()) fail("--methods is empty (give at least one method)");
  checkField(trials >= 1 && trials <= 100000, "BenchConfig", "trials", trials,
             "must be in [1, 100000]");
  checkField(time_limit_s >= 0 && std::isfinite(time_limit_s), "BenchConfig", "time_limit_s",
             time_limit_s, "must be >= 0 s (0 = per-scene default)");
  checkField(start_disc_radius_m >= 0 && start_disc_radius_m < 5, "BenchConfig",
             "start_disc_radius_m", start_disc_radius_m, "must be in [0, 5) m");
  checkField(start_yaw_range_rad >= 0 && start_yaw_range_rad <= kPi, "BenchConfig",
             "start_yaw_range_rad", start_yaw_range_rad, "must be in [0, pi]");
  checkField(depth_noise_std_per_m2 >= 0, "BenchConfig", "depth_noise_std_per_m2",
             depth_noise_std_per_m2, "must be >= 0");
  checkField(missed_detection_probability >= 0 && missed_detection_probability <= 1, "BenchConfig",
             "missed_detection_probability", missed_detection_probability, "must be in [0, 1]");
  const double episodes =
      static_cast<double>(scenes.size()) * static_cast<double>(methods.size()) * trials;
  checkField(episodes <= 1e6, "BenchConfig", "scenes x methods x trials", episodes,
             "must be <= 1000000 episodes");
  const std::set<std::string> unique_scenes(scenes.begin(), scenes.end());
  if (unique_scenes.size() != scenes.size()) fail("--scenes lists a scene twice: ", join(scenes));
  const std::set<std::string> unique_methods(methods.begin(), methods.end());
  if (unique_methods.size() != methods.size())
    fail("--methods lists a method twice: ", join(methods));
  for (const auto& f : faults) mission::faultProfile(f);  // names the accepted profiles
  const std::set<std::string> unique_faults(faults.begin(), faults.end());
  if (unique_faults.size() != faults.size()) fail("--faults lists a fault twice: ", join(faults));
  if (!faults.empty() && (depth_noise_std_per_m2 > 0 || missed_detection_probability > 0)) {
    fail(
        "--faults and --depth-noise / --missed-detection exclude each other (a fault profile sets "
        "the noise)");
  }
  checkField(episodes * static_cast<double>(std::max<std::size_t>(faults.size(), 1)) <= 1e6,
             "BenchConfig", "scenes x methods x faults x trials", episodes,
             "must be <= 1000000 episodes");
}

nlohmann::json BenchConfig::toJson() const {
  nlohmann::json j;
  j["preset"] = preset;
  j["scenes"] = scenes;
  j["methods"] = methods;
  j["trials"] = trials;
  j["base_seed"] = base_seed;
  nlohmann::json limits = nlohmann::json::object();
  for (const auto& s : scenes) limits[s] = timeLimitFor(s);
  j["time_limit_s"] = limits;
  j["start_disc_radius_m"] = start_disc_radius_m;
  j["start_yaw_range_rad"] = start_yaw_range_rad;
  j["depth_noise_std_per_m2"] = depth_noise_std_per_m2;
  j["missed_detection_probability"] = missed_detection_probability;
  j["stop_on_target"] = stop_on_target;
  if (no_target) j["no_target"] = true;       // absent = search missions (older manifests)
  if (!faults.empty()) j["faults"] = faults;  // absent = no fault dimension (older manifests)
  if (!search_path.empty()) j["search_path"] = search_path;  // absent = none (older manifests)
  if (!label_map.empty()) j["label_map"] = label_map;
  return j;
}

BenchConfig BenchConfig::fromJson(const nlohmann::json& j) {
  try {
    BenchConfig c;
    c.preset = j.value("preset", std::string());
    c.scenes = j.at("scenes").get<std::vector<std::string>>();
    c.methods = j.at("methods").get<std::vector<std::string>>();
    // Integers are checked before the conversion (a float or huge value would not fit).
    const auto& trials = j.at("trials");
    if (!trials.is_number_integer() || trials.get<std::int64_t>() < 1 ||
        trials.get<std::int64_t>() > 100000) {
      fail("bench manifest: config.trials = ", trials.dump(),
           ": must be an integer in [1, 100000]");
    }
    c.trials = trials.get<int>();
    const auto& base_seed = j.at("base_seed");
    if (!base_seed.is_number_unsigned()) {
      fail("bench manifest: config.base_seed = ", base_seed.dump(),
           ": must be a non-negative integer");
    }
    c.base_seed = base_seed.get<std::uint64_t>();
    // Per-scene limits are stored resolved; a uniform non-default limit becomes time_limit_s.
    std::set<double> limits;
    bool all_default = true;
    for (const auto& s : c.scenes) {
      const double v = j.at("time_limit_s").at(s);
      limits.insert(v);
      all_default = all_default && v == defaultTimeLimit(s);
    }
    c.time_limit_s = (all_default || limits.size() != 1) ? 0.0 : *limits.begin();
    c.start_disc_radius_m = j.at("start_disc_radius_m");
    c.start_yaw_range_rad = j.at("start_yaw_range_rad");
    c.depth_noise_std_per_m2 = j.at("depth_noise_std_per_m2");
    c.missed_detection_probability = j.at("missed_detection_probability");
    c.stop_on_target = j.at("stop_on_target");
    c.no_target = j.value("no_target", false);
    if (j.contains("faults")) c.faults = j.at("faults").get<std::vector<std::string>>();
    if (j.contains("search_path"))
      c.search_path = j.at("search_path").get<std::vector<std::string>>();
    if (j.contains("label_map")) c.label_map = j.at("label_map").get<std::string>();
    return c;
  } catch (const nlohmann::json::exception& e) {
    fail("bench manifest: bad or missing config key (", e.what(), ")");
  }
}

nlohmann::json parseManifest(const std::string& text, const std::string& source) {
  nlohmann::json m;
  try {
    m = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    fail(source, ": not valid JSON (", e.what(), ")");
  }
  if (!m.is_object() || !m.contains("format") || m["format"] != kFormat || !m.contains("config")) {
    fail(source, ": not a stem bench manifest (format must be \"", kFormat, "\")");
  }
  if (!m["config"].is_object()) fail(source, ": config must be an object");
  try {
    const BenchConfig config = BenchConfig::fromJson(m["config"]);
    config.validate();
  } catch (const Error& e) {
    fail(source, ": ", e.what());
  }
  if (!m.contains("shard") || !(m["shard"].is_null() || m["shard"].is_string())) {
    fail(source, ": shard must be null or a string \"i/n\"");
  }
  if (m["shard"].is_string()) Shard::parse(m["shard"].get<std::string>());
  if (m.contains("method_file_hashes") && !m["method_file_hashes"].is_object()) {
    fail(source, ": method_file_hashes must be an object");
  }
  return m;
}

double BenchConfig::timeLimitFor(const std::string& scene) const {
  return time_limit_s > 0 ? time_limit_s : defaultTimeLimit(scene);
}

double defaultTimeLimit(const std::string& /*scene*/) { return 300.0; }

std::vector<std::string> presetNames() {
  return {"paper-comparison", "paper-ablation",    "paper",
          "generalisation",   "semantic-ablation", "robustness"};
}

namespace {

/// The five methods of the semantic study (issue 13): two baselines and three STEM variants.
std::vector<std::string> studyMethods() {
  return {"fuel-original", "fuel-complete", "stem-paper", "stem-original", "stem"};
}

/// Generated scenes family:0 ... family:(count - 1).
void addGenerated(std::vector<std::string>& scenes, const std::string& family, int count) {
  for (int s = 0; s < count; ++s) scenes.push_back(family + ":" + std::to_string(s));
}

}  // namespace

BenchConfig presetConfig(const std::string& name) {
  BenchConfig c;
  c.preset = name;
  if (name == "paper-comparison") {
    c.scenes = {"earthquake", "cave"};
    c.methods = studyMethods();
  } else if (name == "paper-ablation") {
    c.scenes = {"earthquake", "cave"};
    c.methods = {"greedy", "tsp", "stem-paper"};
  } else if (name == "paper") {
    c.scenes = {"earthquake", "cave"};
    c.methods = studyMethods();
    c.methods.insert(c.methods.end(), {"greedy", "tsp"});
  } else if (name == "semantic-ablation") {
    // stem with each switch off, stem-paper with each switch on (config/ablation/), 10 trials of
    // the paper scenes (the generated families: docs/results.md gives the command).
    c.scenes = {"earthquake", "cave"};
    c.methods = {"stem", "stem-paper"};
    for (const char* variant :
         {"stem-no-belief", "stem-no-expected-time", "stem-no-range", "stem-no-fallback",
          "stem-no-sightings", "stem-paper+belief", "stem-paper+range", "stem-paper+fallback",
          "stem-paper+sightings"}) {
      c.methods.push_back(planner::configDirectory() + "/ablation/" + variant + ".yaml");
    }
    c.trials = 10;
  } else if (name == "generalisation") {
    addGenerated(c.scenes, "earthquake-gen", 20);
    addGenerated(c.scenes, "cave-gen", 20);
    c.methods = studyMethods();
    c.trials = 1;
    // The scene seed is what varies; every method starts from the scene's own start pose.
    c.start_disc_radius_m = 0.0;
    c.start_yaw_range_rad = 0.0;
  } else if (name == "robustness") {
    // Issue 14: the paper scenes with each sensor fault alone and all together (levels:
    // mission::faultProfile, docs/bench.md), for stem and the strongest baseline.
    c.scenes = {"earthquake", "cave"};
    c.methods = {"fuel-complete", "stem"};
    c.faults = mission::faultProfileNames();
    c.trials = 5;
  } else {
    fail("unknown preset '", name, "' (accepted: ", join(presetNames(), ", "), ")");
  }
  return c;
}

// ---- episodes and shards ----

std::string Episode::id() const {
  return safeName(scene) + "__" + safeName(method) + (fault.empty() ? "" : "__" + safeName(fault)) +
         "__t" + std::to_string(trial);
}

std::vector<Episode> episodeList(const BenchConfig& config) {
  std::vector<Episode> out;
  std::set<std::string> ids;
  const std::vector<std::string> faults =
      config.faults.empty() ? std::vector<std::string>{""} : config.faults;
  for (const auto& scene : config.scenes) {
    for (const auto& method : config.methods) {
      for (const auto& fault : faults) {
        for (int t = 0; t < config.trials; ++t) {
          Episode e{scene, method, t, config.base_seed + static_cast<std::uint64_t>(t), fault};
          if (!ids.insert(e.id()).second) {
            fail("two episodes map to the file name '", e.id(),
                 "' (scene or method names differ only in special characters)");
          }
          out.push_back(std::move(e));
        }
      }
    }
  }
  return out;
}

Shard Shard::parse(const std::string& text) {
  Shard s;
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used = 0;
    s.index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("trailing");
    const std::string rest = text.substr(slash + 1);
    s.count = std::stoi(rest, &used);
    if (used != rest.size()) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    fail("--shard '", text, "': expected i/n with integers 1 <= i <= n (e.g. 2/8)");
  }
  if (s.count < 1 || s.index < 1 || s.index > s.count) {
    fail("--shard '", text, "': expected 1 <= i <= n");
  }
  return s;
}

std::string Shard::toString() const { return std::to_string(index) + "/" + std::to_string(count); }

std::vector<Episode> shardOf(const std::vector<Episode>& episodes, const Shard& shard) {
  std::vector<Episode> out;
  for (std::size_t k = 0; k < episodes.size(); ++k) {
    if (static_cast<int>(k % static_cast<std::size_t>(shard.count)) == shard.index - 1)
      out.push_back(episodes[k]);
  }
  return out;
}

bool isTimingColumn(const std::string& c) {
  return c == "wall_time_s" || c == "real_time_factor" || c.rfind("planning_ms.", 0) == 0 ||
         c.rfind("iteration_ms.", 0) == 0 || c.rfind("stage_ms.", 0) == 0;
}

}  // namespace stem::app::bench
