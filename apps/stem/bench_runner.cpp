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

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "stem-bench-1";

std::string join(const std::vector<std::string>& items, const std::string& separator = ",") {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? separator : "") + items[i];
  return out;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, ": cannot open for reading");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json readJson(const std::string& path) {
  const std::string text = readText(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    fail(path, ": not valid JSON (", e.what(), ")");
  }
}

/// Writes `text` to `path` through a temporary file and a rename, so readers (and a resumed run
/// after a kill) see either the old or the complete new file.
void writeAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail(tmp, ": cannot open for writing");
    out << text;
    out.flush();
    if (!out) fail(tmp, ": write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) fail(path, ": cannot rename ", tmp, " into place: ", ec.message());
}

/// 64-bit FNV-1a of a file's bytes, as hex ("" when the file cannot be read).
std::string fileHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::uint64_t h = 1469598103934665603ULL;
  char c;
  while (in.get(c)) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  std::ostringstream s;
  s << std::hex << std::setw(16) << std::setfill('0') << h;
  return s.str();
}

bool isBuiltinMethod(const std::string& name) {
  const auto names = planner::methodNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string methodFile(const std::string& method) {
  return isBuiltinMethod(method) ? planner::configDirectory() + "/" + method + ".yaml" : method;
}

std::string safeName(const std::string& s) {
  std::string out;
  for (const char c : s) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_';
    out += ok ? c : '-';
  }
  return out;
}

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const long s = std::lround(seconds);
  std::ostringstream o;
  if (s >= 3600)
    o << s / 3600 << "h" << std::setw(2) << std::setfill('0') << (s % 3600) / 60 << "m";
  else if (s >= 60)
    o << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60 << "s";
  else
    o << s << "s";
  return o.str();
}

// ---- top-down data <-> JSON (cells run-length encoded) ----

nlohmann::json topdownToJson(const TopdownData& d) {
  nlohmann::json j;
  j["title"] = d.title;
  j["extent"] = {d.x_min, d.x_max, d.y_min, d.y_max};
  j["nx"] = d.nx;
  j["ny"] = d.ny;
  nlohmann::json runs = nlohmann::json::array();  // [state, length, state, length, ...]
  for (std::size_t i = 0; i < d.cells.size();) {
    std::size_t k = i + 1;
    while (k < d.cells.size() && d.cells[k] == d.cells[i]) ++k;
    runs.push_back(d.cells[i]);
    runs.push_back(k - i);
    i = k;
  }
  j["cells_rle"] = runs;
  nlohmann::json traj = nlohmann::json::array();
  double last_t = -1e9;
  for (const auto& p : d.trajectory) {
    if (p.t - last_t < 0.2 && &p != &d.trajectory.back()) continue;  // 5 Hz is plenty for a plot
    last_t = p.t;
    traj.push_back({p.x, p.y, p.t});
  }
  j["trajectory"] = traj;
  j["start"] = {d.start.x, d.start.y};
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& t : d.targets) targets.push_back({t.x, t.y});
  j["targets"] = targets;
  j["target_found"] = d.target_found;
  return j;
}

TopdownData topdownFromJson(const nlohmann::json& j) {
  TopdownData d;
  d.title = j.at("title").get<std::string>();
  d.x_min = j.at("extent").at(0);
  d.x_max = j.at("extent").at(1);
  d.y_min = j.at("extent").at(2);
  d.y_max = j.at("extent").at(3);
  d.nx = j.at("nx");
  d.ny = j.at("ny");
  const auto& runs = j.at("cells_rle");
  for (std::size_t i = 0; i + 1 < runs.size(); i += 2) {
    d.cells.insert(d.cells.end(), runs[i + 1].get<std::size_t>(), runs[i].get<unsigned char>());
  }
  if (d.cells.size() != static_cast<std::size_t>(std::max(0, d.nx)) * std::max(0, d.ny))
    d.cells.clear();
  for (const auto& p : j.at("trajectory")) d.trajectory.push_back({p.at(0), p.at(1), p.at(2)});
  d.start = {j.at("start").at(0), j.at("start").at(1)};
  for (const auto& t : j.at("targets")) d.targets.push_back({t.at(0), t.at(1)});
  d.target_found = j.at("target_found");
  return d;
}

// ---- manifest ----

nlohmann::json makeManifest(const BenchConfig& config, const std::optional<Shard>& shard) {
  nlohmann::json m;
  m["format"] = kFormat;
  m["config"] = config.toJson();
  nlohmann::json hashes = nlohmann::json::object();
  for (const auto& method : config.methods) hashes[method] = fileHash(methodFile(method));
  m["method_file_hashes"] = hashes;
  m["shard"] = shard ? nlohmann::json(shard->toString()) : nlohmann::json(nullptr);
  m["stem_version"] = STEM_VERSION;
  return m;
}

/// Describes how two manifests differ in the keys that define a configuration ("" = same).
std::string manifestDifference(const nlohmann::json& have, const nlohmann::json& want,
                               bool compare_shard) {
  std::vector<std::string> diffs;
  const auto& hc = have.at("config");
  const auto& wc = want.at("config");
  std::set<std::string> keys;
  for (auto it = hc.begin(); it != hc.end(); ++it) keys.insert(it.key());
  for (auto it = wc.begin(); it != wc.end(); ++it) keys.insert(it.key());
  for (const auto& k : keys) {
    if (k == "preset") continue;  // informational
    const auto a = hc.contains(k) ? hc[k].dump() : "(none)";
    const auto b = wc.contains(k) ? wc[k].dump() : "(none)";
    if (a != b) diffs.push_back(k + ": " + a + " there vs " + b + " here");
  }
  const auto hh = have.value("method_file_hashes", nlohmann::json::object());
  const auto wh = want.value("method_file_hashes", nlohmann::json::object());
  for (auto it = wh.begin(); it != wh.end(); ++it) {
    if (hh.contains(it.key()) && hh[it.key()] != it.value()) {
      diffs.push_back("the method file of '" + it.key() + "' changed since that run");
    }
  }
  if (compare_shard &&
      have.value("shard", nlohmann::json()) != want.value("shard", nlohmann::json())) {
    diffs.push_back("shard: " + have.value("shard", nlohmann::json()).dump() + " there vs " +
                    want.value("shard", nlohmann::json()).dump() + " here");
  }
  return join(diffs, "; ");
}

nlohmann::json readManifest(const std::string& directory) {
  const std::string path = directory + "/manifest.json";
  return parseManifest(readText(path), path);
}

/// Checks that `directory` can receive episodes of `manifest`: it does not exist, is empty, or is
/// a bench directory of the same configuration. Never modifies anything.
void checkDirectory(const std::string& directory, const nlohmann::json& manifest,
                    bool compare_shard) {
  if (!fs::exists(directory)) return;
  if (!fs::is_directory(directory)) fail(directory, ": exists and is not a directory");
  if (fs::exists(directory + "/manifest.json")) {
    const nlohmann::json have = readManifest(directory);
    const std::string diff = manifestDifference(have, manifest, compare_shard);
    if (!diff.empty()) {
      fail(directory, " holds bench results of another configuration (", diff,
           "); nothing was written: use another output directory or the same options");
    }
    return;
  }
  if (!fs::is_empty(directory)) {
    fail(directory,
         " is not empty and has no manifest.json (not a bench directory); nothing was "
         "written: use a new or empty output directory");
  }
}

std::vector<Episode> episodesOfManifest(const nlohmann::json& manifest) {
  return episodeList(BenchConfig::fromJson(manifest.at("config")));
}

struct Group {
  std::string scene, method, fault;
  int episodes = 0, found = 0, complete = 0, collisions = 0, violations = 0;
  int searched = 0;  ///< episodes with a target (not exploration-only)
  std::vector<double> t_star, t_f, explored, path;
};

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

/// Sample standard deviation (n - 1); 0 for a single value, like the paper's "79.8 +- 0.0".
double stddev(const std::vector<double>& v) {
  if (v.size() < 2) return v.empty() ? std::nan("") : 0.0;
  const double m = mean(v);
  double s = 0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

nlohmann::json numberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

std::string meanStd(const std::vector<double>& v) {
  if (v.empty()) return "--";
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << mean(v) << " +- " << stddev(v);
  return s.str();
}

std::string percent(int k, int n) {
  if (n == 0) return "--";
  std::ostringstream s;
  s << std::fixed << std::setprecision(0) << 100.0 * k / n << "%";
  return s.str();
}

void flatten(const nlohmann::json& j, const std::string& prefix,
             std::map<std::string, nlohmann::json>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    }
  } else if (j.is_array() && prefix == "start") {
    static const char* kStartNames[] = {"x", "y", "z", "yaw_rad"};
    for (std::size_t i = 0; i < j.size(); ++i) {
      flatten(j[i], prefix + "." + (i < 4 ? kStartNames[i] : std::to_string(i)), out);
    }
  } else if (j.is_array()) {
    out[prefix] = j.dump();  // variable-length lists (e.g. collision_events): one JSON cell
  } else {
    out[prefix] = j;
  }
}

std::string csvCell(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return v.dump();
}

}  // namespace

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
  std::map<std::string, std::unique_ptr<PriorityTable>> tables;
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
    tables[name] = std::make_unique<PriorityTable>(PriorityTable::forScene(scenes[name]->name));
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
