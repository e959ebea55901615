#include "bench_common.h"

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

namespace stem::app::bench::detail {

std::string join(const std::vector<std::string>& items, const std::string& separator) {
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

}  // namespace stem::app::bench::detail
