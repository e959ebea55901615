#pragma once
// Helpers shared by the bench files (bench_config.cpp, bench_runner.cpp, bench_reports.cpp): file
// I/O, the manifest of a bench directory, the top-down data as JSON, and the statistics and CSV
// cells of the reports. Internal to the `stem` program; namespace stem::app::bench::detail.

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bench_runner.h"
#include "topdown_plot.h"

namespace stem::app::bench::detail {

namespace fs = std::filesystem;

/// Format tag of a bench directory's manifest.json.
inline constexpr const char* kFormat = "stem-bench-1";

// ---- files ----
std::string join(const std::vector<std::string>& items, const std::string& separator = ",");
/// Whole file as text; throws stem::Error naming the file.
std::string readText(const std::string& path);
/// A JSON file; throws stem::Error naming the file and the parse error.
nlohmann::json readJson(const std::string& path);
/// Writes `text` to path via a temporary file and a rename (readers never see half a file).
void writeAtomically(const std::string& path, const std::string& text);
/// FNV-1a hash of a file's bytes (hex; "" when it cannot be read), for the manifest's method files.
std::string fileHash(const std::string& path);
bool isBuiltinMethod(const std::string& name);
/// The YAML file of a method: config/<name>.yaml for a built-in name, else the path itself.
std::string methodFile(const std::string& method);
/// `s` with every character outside [A-Za-z0-9._-] replaced by '-', for file names.
std::string safeName(const std::string& s);
/// "1h02m", "3m05s", "12s"; "--" for a negative or non-finite time.
std::string formatDuration(double seconds);

// ---- top-down data (cells run-length encoded) ----
nlohmann::json topdownToJson(const TopdownData& d);
TopdownData topdownFromJson(const nlohmann::json& j);

// ---- manifest ----
nlohmann::json makeManifest(const BenchConfig& config, const std::optional<Shard>& shard);
/// Why two manifests describe different benches ("" when they agree).
std::string manifestDifference(const nlohmann::json& have, const nlohmann::json& want,
                               bool compare_shard);
nlohmann::json readManifest(const std::string& directory);
/// Checks that `directory` can receive episodes of `manifest`: it does not exist, is empty, or is
/// a bench directory of the same configuration. Never modifies anything.
void checkDirectory(const std::string& directory, const nlohmann::json& manifest,
                    bool compare_shard);
std::vector<Episode> episodesOfManifest(const nlohmann::json& manifest);

// ---- statistics and tables ----
/// Episodes of one (scene, method, fault) row of a report.
struct Group {
  std::string scene, method, fault;
  int episodes = 0, found = 0, complete = 0, collisions = 0, violations = 0;
  int searched = 0;  ///< episodes with a target (not exploration-only)
  std::vector<double> t_star, t_f, explored, path;
};
double mean(const std::vector<double>& v);
/// Sample standard deviation (n - 1); 0 for a single value, like the paper's "79.8 +- 0.0".
double stddev(const std::vector<double>& v);
nlohmann::json numberOrNull(double v);
/// "m +- s" with one decimal, "--" for no values.
std::string meanStd(const std::vector<double>& v);
/// k / n as a whole percentage ("45%"), "--" for n = 0.
std::string percent(int k, int n);
/// Flattens nested JSON into dotted keys ("start" lists become start.x ...; other lists one cell).
void flatten(const nlohmann::json& j, const std::string& prefix,
             std::map<std::string, nlohmann::json>& out);
/// A CSV cell (strings quoted when they hold a comma, quote or newline).
std::string csvCell(const nlohmann::json& v);

}  // namespace stem::app::bench::detail
