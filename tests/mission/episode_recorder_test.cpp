// The episode recorder (issue 19): recording leaves the episode bit-identical, and the record's
// voxel deltas replay to exactly the planner's occupied and frontier voxels (with D) at every
// iteration.

#include "stem/mission/episode_recorder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "stem/core/error.h"
#include "stem/mission/mission.h"
#include "stem/planner/planner_config.h"
#include "stem/semantics/priority_table.h"
#include "stem/sim/scene_loader.h"

namespace stem::mission {
namespace {

namespace fs = std::filesystem;

/// What the planner held at one planning iteration (for comparison with the replayed record).
struct Snapshot {
  std::set<std::uint32_t> occupied;
  std::map<std::uint32_t, double> frontier_d;
  std::size_t nodes = 0, tour = 0;
  double t_s = 0;
};

struct Episode {
  MissionResult result;
  std::vector<Snapshot> snapshots;
};

Episode runRoom(const std::string& record_dir, double time_limit_s) {
  const sim::Scene scene = sim::loadScene(std::string(STEM_TEST_DATA_DIR) + "/mission/room.yaml");
  const planner::PlannerConfig config = planner::loadMethod("stem", scene.name);
  MissionOptions options;
  options.seed = 3;
  options.time_limit_s = time_limit_s;
  Episode run;
  std::unique_ptr<EpisodeRecorder> recorder;
  if (!record_dir.empty()) {
    recorder = std::make_unique<EpisodeRecorder>(record_dir);
    options.observer = [&](const sim::Observation& o, const planner::SearchPlanner& p,
                           bool planned) {
      recorder->observe(o, p, planned);
      if (!planned) return;
      Snapshot s;
      s.t_s = o.t_s;
      const auto n = p.occupancy().geometry().numVoxels();
      for (VoxelAddress a = 0; a < n; ++a)
        if (p.occupancy().isOccupiedAt(a)) s.occupied.insert(static_cast<std::uint32_t>(a));
      for (const auto& c : p.frontiers().clusters())
        for (const VoxelAddress a : c.voxels)
          s.frontier_d[static_cast<std::uint32_t>(a)] = p.gain().diffusion().value(a);
      s.nodes = p.gain().nodes().size();
      s.tour = p.tour().size();
      run.snapshots.push_back(std::move(s));
    };
  }
  Mission mission(scene, config, semantics::PriorityTable::earthquake(), options);
  run.result = mission.run();
  if (recorder) recorder->finish(mission);
  return run;
}

/// Minimal reader of iterations.bin (format version 1, docs/viewer.md).
class Reader {
 public:
  explicit Reader(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  template <typename T>
  T get() {
    if (offset_ + sizeof(T) > bytes_.size()) throw std::runtime_error("read past the end");
    T v;
    std::memcpy(&v, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return v;
  }
  void skip(std::size_t n) { offset_ += n; }
  std::size_t offset() const { return offset_; }
  std::size_t size() const { return bytes_.size(); }
  const char* data() const { return bytes_.data(); }

 private:
  std::vector<char> bytes_;
  std::size_t offset_ = 0;
};

TEST(EpisodeRecorder, RecordingLeavesTheEpisodeBitIdentical) {
  const std::string dir = testing::TempDir() + "/stem_record_identical";
  fs::remove_all(dir);
  const Episode plain = runRoom("", 30.0);
  const Episode recorded = runRoom(dir, 30.0);
  const MissionResult& a = plain.result;
  const MissionResult& b = recorded.result;
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    ASSERT_EQ(a.trajectory[i].position_W, b.trajectory[i].position_W) << "frame " << i;
    ASSERT_EQ(a.trajectory[i].yaw_rad, b.trajectory[i].yaw_rad) << "frame " << i;
    ASSERT_EQ(a.trajectory[i].velocity_W, b.trajectory[i].velocity_W) << "frame " << i;
  }
  ASSERT_EQ(a.explored.size(), b.explored.size());
  for (std::size_t i = 0; i < a.explored.size(); ++i)
    ASSERT_EQ(a.explored[i].known_m3, b.explored[i].known_m3) << "frame " << i;
  EXPECT_EQ(a.path_length_m, b.path_length_m);
  EXPECT_EQ(a.planning_iterations, b.planning_iterations);
  EXPECT_EQ(a.time_to_target_s, b.time_to_target_s);
  EXPECT_EQ(a.first_seen_s, b.first_seen_s);
  EXPECT_GT(a.planning_iterations, 3);
}

TEST(EpisodeRecorder, DeltasReplayToThePlannersVoxelsAtEveryIteration) {
  const std::string dir = testing::TempDir() + "/stem_record_replay";
  fs::remove_all(dir);
  const Episode run = runRoom(dir, 30.0);
  ASSERT_GT(run.snapshots.size(), 3u);

  nlohmann::json manifest;
  {
    std::ifstream in(dir + "/record.json");
    ASSERT_TRUE(in) << "record.json missing";
    manifest = nlohmann::json::parse(in);
  }
  EXPECT_EQ(manifest["format"], "stem-episode-record");
  EXPECT_EQ(manifest["version"], kRecordFormatVersion);
  EXPECT_EQ(manifest["iterations"], run.snapshots.size());
  EXPECT_EQ(manifest["iterations"], run.result.planning_iterations);
  EXPECT_EQ(manifest["trajectory"].size(), run.result.trajectory.size());
  EXPECT_EQ(manifest["explored"].size(), run.result.explored.size());
  EXPECT_FALSE(manifest["targets"].empty());
  const double d_max = manifest["d_max"];
  const int image_w = manifest["image"]["width"], image_h = manifest["image"]["height"];
  EXPECT_GT(image_w, 8);
  EXPECT_LE(image_w, 160);

  Reader r(dir + "/iterations.bin");
  char magic[8];
  for (char& c : magic) c = r.get<char>();
  EXPECT_EQ(std::string(magic, 7), "STEMREC");
  EXPECT_EQ(r.get<std::uint32_t>(), 1u);
  ASSERT_EQ(r.get<std::uint32_t>(), run.snapshots.size());

  std::set<std::uint32_t> occupied;
  std::map<std::uint32_t, std::uint8_t> frontier;
  int iterations_with_image_content = 0;
  for (std::size_t k = 0; k < run.snapshots.size(); ++k) {
    const Snapshot& s = run.snapshots[k];
    const std::size_t end = r.get<std::uint32_t>() + r.offset();
    EXPECT_EQ(r.get<double>(), s.t_s);
    r.skip(4 * 4 + 4 + 6 * 4 + 2 + 4 + 4 * 4 +
           4);  // pose, explored, timings, codes, goal, clusters
    const auto nodes = r.get<std::uint32_t>();
    EXPECT_EQ(nodes, s.nodes) << "iteration " << k;
    r.skip(nodes * 26);
    const auto tour = r.get<std::uint32_t>();
    EXPECT_EQ(tour, s.tour) << "iteration " << k;
    r.skip(tour * 20);
    for (auto n = r.get<std::uint32_t>(); n > 0; --n) occupied.insert(r.get<std::uint32_t>());
    for (auto n = r.get<std::uint32_t>(); n > 0; --n) occupied.erase(r.get<std::uint32_t>());
    const auto n_set = r.get<std::uint32_t>();
    std::vector<std::uint32_t> addresses(n_set);
    for (auto& a : addresses) a = r.get<std::uint32_t>();
    for (const auto a : addresses) frontier[a] = r.get<std::uint8_t>();
    for (auto n = r.get<std::uint32_t>(); n > 0; --n) frontier.erase(r.get<std::uint32_t>());
    for (auto n = r.get<std::uint16_t>(); n > 0; --n) r.skip(6);
    EXPECT_EQ(r.get<std::uint16_t>(), image_w);
    EXPECT_EQ(r.get<std::uint16_t>(), image_h);
    const auto runs = r.get<std::uint32_t>();
    std::size_t pixels = 0;
    bool labelled = false;
    for (std::uint32_t i = 0; i < runs; ++i) {
      const auto value = r.get<std::uint8_t>();  // read before the || (no short circuit)
      labelled = labelled || value != 0;
      pixels += r.get<std::uint16_t>();
    }
    EXPECT_EQ(pixels, static_cast<std::size_t>(image_w) * image_h) << "iteration " << k;
    iterations_with_image_content += labelled ? 1 : 0;
    ASSERT_EQ(r.offset(), end) << "iteration " << k << " length mismatch";

    ASSERT_EQ(occupied, s.occupied) << "occupied voxels differ at iteration " << k;
    ASSERT_EQ(frontier.size(), s.frontier_d.size()) << "iteration " << k;
    for (const auto& [a, d] : s.frontier_d) {
      const auto it = frontier.find(a);
      ASSERT_NE(it, frontier.end()) << "frontier voxel " << a << " missing at iteration " << k;
      EXPECT_NEAR(1.0 + it->second * (d_max - 1.0) / 255.0, d, 0.5 * (d_max - 1.0) / 255.0 + 1e-9);
    }
  }
  EXPECT_EQ(r.offset(), r.size());
  EXPECT_GT(iterations_with_image_content, 0) << "the room's labelled objects never showed up";
  EXPECT_FALSE(run.snapshots.back().occupied.empty());
  EXPECT_FALSE(run.snapshots.front().frontier_d.empty());
}

TEST(EpisodeRecorder, BadDirectoryOrOptionIsAnErrorNamingIt) {
  const std::string file = testing::TempDir() + "/stem_record_not_a_dir";
  std::ofstream(file) << "x";
  try {
    EpisodeRecorder recorder(file + "/record");
    FAIL() << "expected stem::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stem_record_not_a_dir"), std::string::npos) << e.what();
  }
  RecorderOptions options;
  options.image_max_width_px = 2;
  EXPECT_THROW(EpisodeRecorder(testing::TempDir() + "/stem_record_bad", options), Error);
}

}  // namespace
}  // namespace stem::mission
