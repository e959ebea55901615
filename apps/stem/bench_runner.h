#pragma once
// `stem bench`: scenes x methods x trials of simulated missions, run by a pool of worker threads,
// with resumable, shardable and mergeable output directories (docs/bench.md).
//
// A bench directory holds
//   manifest.json            the configuration (BenchConfig::toJson) and the shard; a directory is
//                            only ever extended with episodes of the same configuration;
//   episodes/<id>.json       one file per finished episode (summary.json keys + trial, the explored
//                            volume over time, and the top-down data of trial 0), written to a
//                            temporary file and renamed, so an interruption never leaves half an
//                            episode; these files are the source of truth of every report;
//   episodes.csv, summary.md, summary.json, trajectories.png, time_to_target.png,
//   explored_volume.png      reports, regenerated from episodes/ (writeReports).
//
// Episode seeds: trial k of every scene and method uses seed base_seed + k. The seed draws the
// start pose (uniform in a disc of start_disc_radius_m around the scene's start, yaw uniform in
// +- start_yaw_range_rad), seeds the planner's solvers and the sensor-noise stream. The same trial
// of different methods therefore starts from the same pose (paired comparison).

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace stem::app::bench {

/// What a bench measures. Everything here is recorded in the manifest.
struct BenchConfig {
  std::string preset;  ///< name of the preset the config came from ("" = custom)
  std::vector<std::string> scenes;
  std::vector<std::string> methods;
  int trials = 20;
  std::uint64_t base_seed = 0;
  /// Simulated time limit of every episode [s]; 0 = the per-scene default (defaultTimeLimit).
  double time_limit_s = 0.0;
  double start_disc_radius_m = 0.3;
  double start_yaw_range_rad = 0.2;
  double depth_noise_std_per_m2 = 0.0;
  double missed_detection_probability = 0.0;
  bool stop_on_target = false;
  /// Every episode explores without a target (mission::MissionOptions::exploration_only).
  /// Recorded in the manifest only when true.
  bool no_target = false;
  /// Sensor-fault levels (mission::faultProfileNames()); each scene x method x trial runs once per
  /// level. Empty = no fault dimension: the episodes of older versions, with the two noise fields
  /// above. Recorded in the manifest only when not empty.
  std::vector<std::string> faults;
  /// Scene files only: directories searched for meshes, model:// URIs and includes, and the SDF
  /// label map (sim::SceneLoadOptions; docs/scenes.md). Recorded in the manifest when not empty.
  std::vector<std::string> search_path;
  std::string label_map;

  /// Throws stem::Error naming the field (empty lists, trials < 1, negative values).
  void validate() const;
  nlohmann::json toJson() const;
  static BenchConfig fromJson(const nlohmann::json& j);
  /// The effective time limit of a scene [s].
  double timeLimitFor(const std::string& scene) const;
};

/// Per-scene default time limit [s]: 300 s for every built-in scene (the paper's slowest method
/// explores in 210 +- 26 s) and for scene files.
double defaultTimeLimit(const std::string& scene);

/// paper-comparison, paper-ablation, paper (both), generalisation, semantic-ablation, robustness.
std::vector<std::string> presetNames();
/// Throws stem::Error listing the accepted names for an unknown preset.
BenchConfig presetConfig(const std::string& name);

struct Episode {
  std::string scene;
  std::string method;
  int trial = 0;
  std::uint64_t seed = 0;
  std::string fault;  ///< fault profile ("" = none, the config without a fault dimension)
  /// File-name-safe identifier "<scene>__<method>__t<trial>", with "__<fault>" before the trial
  /// when the config has a fault dimension.
  std::string id() const;
};

/// The full episode list, scene-major, then method, then fault, then trial.
std::vector<Episode> episodeList(const BenchConfig& config);

/// A deterministic slice: shard `index` of `count` (1-based) holds episodes k with
/// k mod count == index - 1 (round robin, so shards get a similar mix of scenes and methods).
struct Shard {
  int index = 1;
  int count = 1;
  /// Parses "i/n"; throws stem::Error unless 1 <= i <= n.
  static Shard parse(const std::string& text);
  std::string toString() const;
};
std::vector<Episode> shardOf(const std::vector<Episode>& episodes, const Shard& shard);

struct RunOptions {
  int jobs = 1;
  Shard shard;
  /// Stop after this many episodes finished in this invocation (0 = no limit); the rest is left
  /// for a later, resumed run.
  int max_episodes = 0;
  bool progress = true;
  /// Also write the full `stem run` outputs of every episode to runs/<id>/.
  bool episode_outputs = false;
  /// With episode_outputs: also the per-iteration record for `stem view` (runs/<id>/record/).
  bool record = false;
  bool plots = true;
};

struct RunStats {
  int total = 0;      ///< episodes of this shard
  int skipped = 0;    ///< already finished before this invocation
  int run = 0;        ///< finished by this invocation
  int remaining = 0;  ///< still missing afterwards
};

/// Runs (or resumes) a bench into `directory`. Validates everything (config, scenes, methods, the
/// directory's manifest) before writing anything: a directory holding another configuration or
/// files that are not a bench's is refused with a stem::Error and left untouched.
RunStats runBench(const BenchConfig& config, const std::string& directory,
                  const RunOptions& options);

/// Parses manifest.json text: JSON, format, a valid config (BenchConfig::fromJson and validate),
/// shard null or "i/n". Throws stem::Error naming `source` on anything else.
nlohmann::json parseManifest(const std::string& text, const std::string& source);

/// Combines bench directories of one configuration (typically the shards of an array job) into
/// `out` (new, empty, or a bench directory of the same configuration), then writes the reports.
/// Duplicated episodes must agree on their deterministic results. Returns the number of episodes.
int mergeBenches(const std::vector<std::string>& inputs, const std::string& out, bool plots = true);

/// Regenerates episodes.csv, summary.md, summary.json (and the plots) from `directory`/episodes.
void writeReports(const std::string& directory, bool plots = true);

/// The summary row of a finished episode as stored in episodes/<id>.json ("summary").
/// Exposed for tests: the episode records of a bench directory in episode-list order.
std::vector<nlohmann::json> loadEpisodeRecords(const std::string& directory);

/// Keys of episodes.csv that depend on the machine rather than on the episode (wall time and
/// latencies); everything else is deterministic for a given configuration and seed.
bool isTimingColumn(const std::string& column);

}  // namespace stem::app::bench
