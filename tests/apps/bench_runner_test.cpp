// Tests of the `stem bench` runner: a tiny bench (2 methods x 2 trials of a short episode on the
// earthquake scene) produces every file; resuming after an interruption recomputes nothing; the
// merge of two shards equals the unsharded run; bad input fails clearly and overwrites nothing.

#include "bench_runner.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "stem/core/error.h"

namespace stem::app::bench {
namespace {

namespace fs = std::filesystem;

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  bool quoted = false;
  for (const char c : line) {
    if (c == '"')
      quoted = !quoted;
    else if (c == ',' && !quoted) {
      out.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  out.push_back(cell);
  return out;
}

/// episodes.csv as rows of column -> value, without the machine-dependent timing columns.
std::vector<std::map<std::string, std::string>> deterministicRows(const fs::path& csv) {
  std::istringstream in(readFile(csv));
  std::string line;
  std::getline(in, line);
  const auto header = splitCsvLine(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto cells = splitCsvLine(line);
    EXPECT_EQ(cells.size(), header.size());
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) {
      if (!isTimingColumn(header[i])) row[header[i]] = cells[i];
    }
    rows.push_back(row);
  }
  return rows;
}

BenchConfig tinyConfig() {
  BenchConfig c;
  c.scenes = {"earthquake"};
  c.methods = {"fuel-complete", "stem"};
  c.trials = 2;
  c.time_limit_s = 4.0;
  c.start_disc_radius_m = 0.3;
  c.start_yaw_range_rad = 0.2;
  return c;
}

RunOptions quietOptions(int jobs = 1) {
  RunOptions o;
  o.jobs = jobs;
  o.progress = false;
  return o;
}

class BenchRunner : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("stem_test_bench_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    // Unsharded, interrupted after 2 episodes, then resumed with 2 workers.
    RunOptions first = quietOptions();
    first.max_episodes = 2;
    interrupted_ = runBench(tinyConfig(), full(), first);
    for (const auto& e : fs::directory_iterator(full() / "episodes")) {
      before_resume_[e.path().filename().string()] = readFile(e.path());
    }
    resumed_ = runBench(tinyConfig(), full(), quietOptions(2));
    // Two shards and their merge.
    for (int i = 1; i <= 2; ++i) {
      RunOptions o = quietOptions();
      o.shard = Shard{i, 2};
      o.plots = false;
      shard_stats_.push_back(runBench(tinyConfig(), shard(i), o));
    }
    merged_count_ = mergeBenches({shard(1).string(), shard(2).string()}, merged().string());
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static fs::path full() { return root_ / "full"; }
  static fs::path shard(int i) { return root_ / ("shard" + std::to_string(i)); }
  static fs::path merged() { return root_ / "merged"; }

  static inline fs::path root_;
  static inline RunStats interrupted_, resumed_;
  static inline std::vector<RunStats> shard_stats_;
  static inline std::map<std::string, std::string> before_resume_;
  static inline int merged_count_ = 0;
};

TEST_F(BenchRunner, TinyBenchProducesAllFiles) {
  for (const char* name : {"manifest.json", "episodes.csv", "summary.md", "summary.json",
                           "trajectories.png", "time_to_target.png", "explored_volume.png"}) {
    ASSERT_TRUE(fs::exists(full() / name)) << name;
    EXPECT_GT(fs::file_size(full() / name), 0u) << name;
  }
  const auto rows = deterministicRows(full() / "episodes.csv");
  ASSERT_EQ(rows.size(), 4u);
  // Episode order: scene, then method, then trial; trial k uses seed k.
  EXPECT_EQ(rows[0].at("method"), "fuel-complete");
  EXPECT_EQ(rows[0].at("trial"), "0");
  EXPECT_EQ(rows[1].at("trial"), "1");
  EXPECT_EQ(rows[1].at("seed"), "1");
  EXPECT_EQ(rows[3].at("method"), "stem");
  for (const auto& row : rows) {
    EXPECT_EQ(row.at("scene"), "earthquake");
    EXPECT_EQ(row.at("time_limit_s"), "4.0");
    for (const char* key :
         {"target_found", "time_to_target_s", "exploration_complete", "exploration_time_s",
          "path_length_m", "collisions", "explored_fraction", "start.x", "start.yaw_rad"}) {
      EXPECT_TRUE(row.count(key)) << key;
    }
    EXPECT_GT(std::stod(row.at("path_length_m")), 0.0);
  }
  // The perturbed start differs between trials and is shared by the methods of one trial.
  EXPECT_NE(rows[0].at("start.x"), rows[1].at("start.x"));
  EXPECT_EQ(rows[0].at("start.x"), rows[2].at("start.x"));
  EXPECT_EQ(rows[1].at("start.yaw_rad"), rows[3].at("start.yaw_rad"));

  const std::string md = readFile(full() / "summary.md");
  EXPECT_NE(md.find("| earthquake | stem | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| earthquake | fuel-complete | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("4 of 4 finished"), std::string::npos) << md;
  const auto summary = nlohmann::json::parse(readFile(full() / "summary.json"));
  ASSERT_EQ(summary.at("groups").size(), 2u);
  EXPECT_EQ(summary.at("groups")[1].at("method"), "stem");
  EXPECT_EQ(summary.at("groups")[1].at("episodes"), 2);
  EXPECT_EQ(summary.at("episodes_finished"), 4);
}

TEST_F(BenchRunner, ResumeRecomputesNothing) {
  EXPECT_EQ(interrupted_.total, 4);
  EXPECT_EQ(interrupted_.run, 2);
  EXPECT_EQ(interrupted_.remaining, 2);
  EXPECT_EQ(before_resume_.size(), 2u);
  EXPECT_EQ(resumed_.skipped, 2);
  EXPECT_EQ(resumed_.run, 2);
  EXPECT_EQ(resumed_.remaining, 0);
  // The episodes finished before the interruption are byte-identical (including wall times).
  for (const auto& [name, text] : before_resume_) {
    EXPECT_EQ(readFile(full() / "episodes" / name), text) << name;
  }
  // A third run finds everything done.
  const RunStats again = runBench(tinyConfig(), full().string(), quietOptions());
  EXPECT_EQ(again.skipped, 4);
  EXPECT_EQ(again.run, 0);
}

TEST_F(BenchRunner, InterruptedEpisodeLeavesNoPartialRecord) {
  // A kill during the rename-into-place leaves at most a .tmp file; the resumed run deletes it
  // and the episode list is unchanged.
  const fs::path stray = full() / "episodes" / "earthquake__stem__t1.json.tmp";
  { std::ofstream(stray) << "{\"partial"; }
  const RunStats again = runBench(tinyConfig(), full().string(), quietOptions());
  EXPECT_EQ(again.run, 0);
  EXPECT_FALSE(fs::exists(stray));
  EXPECT_EQ(loadEpisodeRecords(full().string()).size(), 4u);
}

TEST_F(BenchRunner, MergeOfShardsEqualsUnshardedRun) {
  ASSERT_EQ(shard_stats_.size(), 2u);
  EXPECT_EQ(shard_stats_[0].total, 2);
  EXPECT_EQ(shard_stats_[1].total, 2);
  EXPECT_EQ(merged_count_, 4);
  const auto a = deterministicRows(full() / "episodes.csv");
  const auto b = deterministicRows(merged() / "episodes.csv");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "row " << i;
  // The shards' summaries are partial; the merged one is complete.
  EXPECT_NE(readFile(shard(1) / "summary.md").find("2 of 2 finished"), std::string::npos);
  EXPECT_NE(readFile(merged() / "summary.md").find("4 of 4 finished"), std::string::npos);
  EXPECT_TRUE(fs::exists(merged() / "trajectories.png"));
}

TEST_F(BenchRunner, ShardOfAnotherSliceIsRefused) {
  RunOptions o = quietOptions();
  o.shard = Shard{2, 2};
  const std::string before = readFile(shard(1) / "manifest.json");
  EXPECT_THROW(runBench(tinyConfig(), shard(1).string(), o), Error);
  EXPECT_EQ(readFile(shard(1) / "manifest.json"), before);
}

TEST_F(BenchRunner, OtherConfigurationIsRefusedAndNothingOverwritten) {
  std::map<std::string, std::string> before;
  for (const auto& e : fs::recursive_directory_iterator(full())) {
    if (e.is_regular_file()) before[e.path().string()] = readFile(e.path());
  }
  BenchConfig other = tinyConfig();
  other.trials = 3;
  try {
    runBench(other, full().string(), quietOptions());
    FAIL() << "expected stem::Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("another configuration"), std::string::npos) << what;
    EXPECT_NE(what.find("trials"), std::string::npos) << what;
  }
  other = tinyConfig();
  other.start_disc_radius_m = 0.0;
  EXPECT_THROW(runBench(other, full().string(), quietOptions()), Error);
  // Merging into a directory of another configuration is refused too.
  const fs::path elsewhere = root_ / "elsewhere";
  BenchConfig one = tinyConfig();
  one.methods = {"stem"};
  one.trials = 1;
  one.time_limit_s = 3.0;
  RunOptions o = quietOptions();
  o.plots = false;
  runBench(one, elsewhere.string(), o);
  EXPECT_THROW(mergeBenches({elsewhere.string()}, full().string()), Error);
  EXPECT_THROW(mergeBenches({elsewhere.string(), shard(1).string()}, (root_ / "mix").string()),
               Error);
  EXPECT_FALSE(fs::exists(root_ / "mix"));
  for (const auto& [path, text] : before) EXPECT_EQ(readFile(path), text) << path;
}

TEST(BenchInput, NonBenchDirectoryIsRefused) {
  const fs::path dir =
      fs::temp_directory_path() / ("stem_test_bench_foreign_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir / "notes.txt") << "precious"; }
  try {
    runBench(tinyConfig(), dir.string(), quietOptions());
    FAIL() << "expected stem::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no manifest.json"), std::string::npos) << e.what();
  }
  EXPECT_EQ(readFile(dir / "notes.txt"), "precious");
  EXPECT_FALSE(fs::exists(dir / "episodes"));
  fs::remove_all(dir);
}

TEST(BenchInput, ChangedMethodFileIsRefused) {
  const fs::path dir =
      fs::temp_directory_path() / ("stem_test_bench_method_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path method = dir / "my-stem.yaml";
  fs::copy_file(fs::path(STEM_SOURCE_DIR) / "config" / "stem.yaml", method);
  BenchConfig c = tinyConfig();
  c.methods = {method.string()};
  c.trials = 1;
  c.time_limit_s = 2.0;
  RunOptions o = quietOptions();
  o.plots = false;
  EXPECT_EQ(runBench(c, (dir / "out").string(), o).run, 1);
  { std::ofstream(method, std::ios::app) << "\n# edited\n"; }
  try {
    runBench(c, (dir / "out").string(), o);
    FAIL() << "expected stem::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("changed since that run"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(BenchInput, UnknownPresetSceneOrMethod) {
  try {
    presetConfig("paper-comparisons");
    FAIL() << "expected stem::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("paper-comparison, paper-ablation"), std::string::npos)
        << e.what();
  }
  const fs::path dir =
      fs::temp_directory_path() / ("stem_test_bench_bad_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  BenchConfig c = tinyConfig();
  c.scenes = {"earthquak"};
  try {
    runBench(c, dir.string(), quietOptions());
    FAIL() << "expected stem::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("earthquak"), std::string::npos) << e.what();
  }
  c = tinyConfig();
  c.methods = {"stem", "fuel"};
  try {
    runBench(c, dir.string(), quietOptions());
    FAIL() << "expected stem::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("method 'fuel'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir)) << "nothing may be written for bad input";
  c = tinyConfig();
  c.trials = 0;
  EXPECT_THROW(c.validate(), Error);
  c = tinyConfig();
  c.methods = {"stem", "stem"};
  EXPECT_THROW(c.validate(), Error);
}

TEST(BenchInput, ShardParsingAndSlices) {
  EXPECT_EQ(Shard::parse("2/8").index, 2);
  EXPECT_EQ(Shard::parse("2/8").count, 8);
  for (const char* bad : {"0/2", "3/2", "1", "a/b", "1/0", "1/2x", ""}) {
    EXPECT_THROW(Shard::parse(bad), Error) << bad;
  }
  BenchConfig c = presetConfig("paper");
  const auto all = episodeList(c);
  EXPECT_EQ(all.size(), 2u * 7u * 20u);  // five study methods + greedy + tsp
  std::map<std::string, int> seen;
  for (int i = 1; i <= 7; ++i) {
    for (const auto& e : shardOf(all, Shard{i, 7})) ++seen[e.id()];
  }
  EXPECT_EQ(seen.size(), all.size());
  for (const auto& [id, n] : seen) EXPECT_EQ(n, 1) << id;
  EXPECT_EQ(presetConfig("generalisation").scenes.size(), 40u);
  EXPECT_EQ(presetConfig("generalisation").trials, 1);
}

TEST(BenchInput, RobustnessPresetAddsAFaultDimension) {
  const BenchConfig c = presetConfig("robustness");
  ASSERT_EQ(c.faults.size(), 8u);
  EXPECT_EQ(c.faults.front(), "none");
  EXPECT_EQ(c.faults.back(), "all");
  const auto all = episodeList(c);
  EXPECT_EQ(all.size(), 2u * 2u * 8u * 5u);
  EXPECT_EQ(all[0].id(), "earthquake__fuel-complete__none__t0");
  EXPECT_EQ(all[5].id(), "earthquake__fuel-complete__depth-noise__t0");
  // Round trip, and configs without faults keep their manifest (no "faults" key, ids unchanged).
  const BenchConfig back = BenchConfig::fromJson(c.toJson());
  EXPECT_EQ(back.faults, c.faults);
  const BenchConfig paper = presetConfig("paper");
  EXPECT_FALSE(paper.toJson().contains("faults"));
  EXPECT_EQ(episodeList(paper)[0].id(), "earthquake__fuel-original__t0");
  BenchConfig bad = c;
  bad.faults.push_back("gremlins");
  EXPECT_THROW(bad.validate(), Error);
  bad = c;
  bad.faults.push_back("none");
  EXPECT_THROW(bad.validate(), Error);  // twice
}

TEST(BenchInput, ManifestConfigRoundTrip) {
  BenchConfig c = tinyConfig();
  c.base_seed = 7;
  const BenchConfig back = BenchConfig::fromJson(c.toJson());
  EXPECT_EQ(back.toJson(), c.toJson());
  c.time_limit_s = 0.0;
  EXPECT_EQ(BenchConfig::fromJson(c.toJson()).toJson(), c.toJson());
  // The scene-file options are recorded only when given (older manifests stay as they were).
  EXPECT_FALSE(c.toJson().contains("search_path"));
  EXPECT_FALSE(c.toJson().contains("label_map"));
  c.search_path = {"models", "/opt/models"};
  c.label_map = "labels.yaml";
  const BenchConfig with_files = BenchConfig::fromJson(c.toJson());
  EXPECT_EQ(with_files.search_path, c.search_path);
  EXPECT_EQ(with_files.label_map, c.label_map);
}

TEST(BenchInput, ImportedWorldWithSearchPathAndLabelMap) {
  // An SDF world whose models are only found through the search path, with its label map: the
  // bench loads it (target bound through the label map) and runs one short episode.
  const std::string world = std::string(STEM_TEST_DATA_DIR) + "/worlds/rubble_room";
  const fs::path dir =
      fs::temp_directory_path() / ("stem_test_bench_world_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  BenchConfig c;
  c.scenes = {world + "/rubble_room.sdf"};
  c.methods = {"stem"};
  c.trials = 1;
  c.time_limit_s = 3.0;
  EXPECT_THROW(runBench(c, dir.string(), quietOptions()), Error);  // models not found
  EXPECT_FALSE(fs::exists(dir));
  c.search_path = {world + "/models"};
  c.label_map = world + "/labels.yaml";
  RunOptions options = quietOptions();
  options.plots = false;
  const RunStats stats = runBench(c, dir.string(), options);
  EXPECT_EQ(stats.run, 1);
  EXPECT_EQ(stats.remaining, 0);
  EXPECT_NE(readFile(dir / "manifest.json").find("labels.yaml"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stem::app::bench

namespace stem::app::bench {
namespace {

TEST(BenchInput, NoTargetEpisodesReportExplorationOnly) {
  // `stem bench --no-target`: recorded in the manifest, every episode exploration-only, and the
  // summary gives no success rate (nothing was searched for).
  BenchConfig c = tinyConfig();
  c.methods = {"fuel-complete"};
  c.trials = 1;
  EXPECT_FALSE(c.toJson().contains("no_target"));  // older manifests stay as they were
  c.no_target = true;
  EXPECT_TRUE(BenchConfig::fromJson(c.toJson()).no_target);
  const fs::path dir =
      fs::temp_directory_path() / ("stem_test_bench_no_target_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  RunOptions options = quietOptions();
  options.plots = false;
  EXPECT_EQ(runBench(c, dir.string(), options).run, 1);
  const std::string csv = readFile(dir / "episodes.csv");
  const auto rows = deterministicRows(dir / "episodes.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("exploration_only"), "true");
  EXPECT_EQ(rows[0].at("target_found"), "false");
  EXPECT_NE(readFile(dir / "summary.json").find("\"success_rate\": null"), std::string::npos);
  EXPECT_NE(readFile(dir / "summary.md").find("Exploration-only episodes"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stem::app::bench
