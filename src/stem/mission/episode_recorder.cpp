#include "stem/mission/episode_recorder.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "stem/core/error.h"
#include "stem/mission/mission.h"

namespace stem::mission {

static_assert(std::endian::native == std::endian::little,
              "iterations.bin is written little-endian by copying native values");

void RecorderOptions::validate() const {
  checkField(image_max_width_px >= 8 && image_max_width_px <= 4096, "RecorderOptions",
             "image_max_width_px", image_max_width_px, "must be in [8, 4096] px");
}

namespace {

constexpr char kMagic[8] = {'S', 'T', 'E', 'M', 'R', 'E', 'C', '\0'};
constexpr std::streamoff kCountOffset = 12;  ///< magic (8) + version (4)

template <typename T>
void put(std::vector<char>& out, T value) {
  // resize + memcpy rather than insert(bytes, bytes + n): GCC 12 reports a false -Warray-bounds
  // for the inlined insert of a small array.
  const std::size_t at = out.size();
  out.resize(at + sizeof(T));
  std::memcpy(out.data() + at, &value, sizeof(T));
}
void putF32(std::vector<char>& out, double value) { put(out, static_cast<float>(value)); }
void putU32(std::vector<char>& out, std::size_t value) {
  if (value > std::numeric_limits<std::uint32_t>::max()) fail("episode record: count overflow");
  put(out, static_cast<std::uint32_t>(value));
}
std::int32_t clusterId(frontier::ClusterId id) {
  return id < 0 || id > std::numeric_limits<std::int32_t>::max() ? -1
                                                                 : static_cast<std::int32_t>(id);
}
/// Rounded to 1e-3 so the JSON stays short.
double r3(double v) { return std::round(v * 1000.0) / 1000.0; }
nlohmann::json vec(const Vec3& v) { return {r3(v.x()), r3(v.y()), r3(v.z())}; }

}  // namespace

EpisodeRecorder::EpisodeRecorder(std::string directory, RecorderOptions options)
    : directory_(std::move(directory)), options_(options) {
  options_.validate();
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) fail(directory_, ": cannot create the record directory: ", ec.message());
  const std::string path = directory_ + "/iterations.bin";
  bin_.open(path, std::ios::binary | std::ios::trunc);
  if (!bin_) fail(path, ": cannot open for writing");
  bin_.write(kMagic, sizeof(kMagic));
  std::vector<char> header;
  put(header, static_cast<std::uint32_t>(kRecordFormatVersion));
  put(header, static_cast<std::uint32_t>(0));  // iteration count, patched by finish()
  bin_.write(header.data(), static_cast<std::streamsize>(header.size()));
}

EpisodeRecorder::~EpisodeRecorder() = default;

std::function<void(const sim::Observation&, const planner::SearchPlanner&, bool)>
EpisodeRecorder::observer() {
  return [this](const sim::Observation& observation, const planner::SearchPlanner& planner,
                bool planned) { observe(observation, planner, planned); };
}

void EpisodeRecorder::start(const sim::Observation& observation,
                            const planner::SearchPlanner& planner) {
  geometry_ = planner.occupancy().geometry();
  occupied_.assign(geometry_.numVoxels(), 0);
  d_max_ = std::max(1.0 + 1e-6, planner.config().priority.p_max);
  // The camera mount (T_B_C = T_W_B^-1 T_W_C) and field of view, for the frustum.
  camera_offset_B_ = (observation.pose.toTransform().inverse() * observation.T_W_C).translation();
  if (observation.intrinsics) {
    const CameraIntrinsics& k = *observation.intrinsics;
    hfov_rad_ = 2.0 * std::atan(0.5 * k.width / k.fx);
    vfov_rad_ = 2.0 * std::atan(0.5 * k.height / k.fy);
  }
  const LabelImage& labels = observation.frame->labels;
  image_stride_ =
      std::max(1, (labels.width() + options_.image_max_width_px - 1) / options_.image_max_width_px);
  image_width_ = (labels.width() + image_stride_ - 1) / image_stride_;
  image_height_ = (labels.height() + image_stride_ - 1) / image_stride_;
  started_ = true;
}

void EpisodeRecorder::observe(const sim::Observation& observation,
                              const planner::SearchPlanner& planner, bool planned) {
  if (!started_) start(observation, planner);
  // Every voxel a frame can change lies within the ray length of its camera.
  const double reach = planner.config().map.max_ray_length_m + 2.0 * geometry_.resolution();
  const Vec3 camera_W = observation.T_W_C.translation();
  const AlignedBox around{camera_W - Vec3::Constant(reach), camera_W + Vec3::Constant(reach)};
  if (around.isValid()) dirty_ = dirty_.merged(geometry_.indexBoxOf(around));
  if (planned) recordIteration(observation, planner);
}

std::uint8_t EpisodeRecorder::code(std::vector<std::string>& table, const std::string& name) {
  auto it = std::find(table.begin(), table.end(), name);
  if (it == table.end()) {
    if (table.size() >= 255) fail("episode record: more than 255 distinct names");
    table.push_back(name);
    it = table.end() - 1;
  }
  return static_cast<std::uint8_t>(it - table.begin());
}

void EpisodeRecorder::recordIteration(const sim::Observation& observation,
                                      const planner::SearchPlanner& planner) {
  const planner::PlanningRecord& record = planner.planningRecords().back();
  const map::OccupancyGrid& occupancy = planner.occupancy();
  std::vector<char>& b = buffer_;
  b.clear();
  put(b, observation.t_s);
  const Pose& body = observation.pose;
  putF32(b, body.position_W.x());
  putF32(b, body.position_W.y());
  putF32(b, body.position_W.z());
  putF32(b, body.yaw_rad);
  putF32(b, occupancy.knownVolumeM3());
  const planner::StageTimings& t = record.timings;
  for (const double ms :
       {t.map_ms, t.semantics_ms, t.frontier_ms, t.gain_ms, t.route_ms, t.motion_ms})
    putF32(b, ms);
  put(b, code(triggers_, planner::toString(record.trigger)));
  put(b, code(outcomes_, planner::toString(record.outcome)));

  // Goal: the node of the goal cluster (the first of the tour when planned).
  put(b, clusterId(record.goal_cluster));
  const gain::PlannerNode* goal = nullptr;
  for (const auto& node : planner.tour())
    if (node.cluster == record.goal_cluster && !goal) goal = &node;
  for (const auto& node : planner.gain().nodes())
    if (node.cluster == record.goal_cluster && !goal) goal = &node;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  putF32(b, goal ? goal->position_W.x() : nan);
  putF32(b, goal ? goal->position_W.y() : nan);
  putF32(b, goal ? goal->position_W.z() : nan);
  putF32(b, goal ? goal->yaw_rad : nan);
  putU32(b, planner.frontiers().clusters().size());

  const auto& nodes = planner.gain().nodes();
  putU32(b, nodes.size());
  for (const auto& node : nodes) {
    put(b, clusterId(node.cluster));
    putF32(b, node.position_W.x());
    putF32(b, node.position_W.y());
    putF32(b, node.position_W.z());
    putF32(b, node.yaw_rad);
    putF32(b, node.gain);
    put(b, static_cast<std::uint16_t>(std::clamp(node.visible, 0, 65535)));
  }
  const auto& tour = planner.tour();
  putU32(b, tour.size());
  for (const auto& node : tour) {
    put(b, clusterId(node.cluster));
    putF32(b, node.position_W.x());
    putF32(b, node.position_W.y());
    putF32(b, node.position_W.z());
    putF32(b, node.yaw_rad);
  }

  // Occupied voxels: changes inside the region the frames since the last iteration could touch
  // (ascending address).
  std::vector<std::uint32_t> occupied_add, occupied_remove;
  if (!dirty_.empty()) {
    for (int x = dirty_.min.x(); x < dirty_.max.x(); ++x)
      for (int y = dirty_.min.y(); y < dirty_.max.y(); ++y)
        for (int z = dirty_.min.z(); z < dirty_.max.z(); ++z) {
          const VoxelAddress a = geometry_.indexToAddress(Index3(x, y, z));
          const std::uint8_t now = occupancy.isOccupiedAt(a) ? 1 : 0;
          if (now == occupied_.get(a)) continue;
          (now ? occupied_add : occupied_remove).push_back(static_cast<std::uint32_t>(a));
          occupied_.ref(a) = now;
        }
  }
  dirty_ = IndexBox{};
  putU32(b, occupied_add.size());
  for (const auto a : occupied_add) put(b, a);
  putU32(b, occupied_remove.size());
  for (const auto a : occupied_remove) put(b, a);

  // Frontier voxels (members of the clusters) with quantised D, diffed against the last iteration.
  std::vector<std::pair<std::uint32_t, std::uint8_t>> frontier;
  const gain::FrontierDiffusion& diffusion = planner.gain().diffusion();
  for (const auto& cluster : planner.frontiers().clusters()) {
    for (const VoxelAddress a : cluster.voxels) {
      const double d = std::clamp(diffusion.value(a), 1.0, d_max_);
      const auto q = static_cast<std::uint8_t>(std::lround((d - 1.0) / (d_max_ - 1.0) * 255.0));
      frontier.emplace_back(static_cast<std::uint32_t>(a), q);
    }
  }
  std::sort(frontier.begin(), frontier.end());
  std::vector<std::pair<std::uint32_t, std::uint8_t>> frontier_set;
  std::vector<std::uint32_t> frontier_remove;
  {
    std::size_t i = 0, j = 0;
    while (i < frontier.size() || j < frontier_.size()) {
      if (j == frontier_.size() ||
          (i < frontier.size() && frontier[i].first < frontier_[j].first)) {
        frontier_set.push_back(frontier[i++]);
      } else if (i == frontier.size() || frontier_[j].first < frontier[i].first) {
        frontier_remove.push_back(frontier_[j++].first);
      } else {
        if (frontier[i].second != frontier_[j].second) frontier_set.push_back(frontier[i]);
        ++i;
        ++j;
      }
    }
  }
  frontier_ = std::move(frontier);
  putU32(b, frontier_set.size());
  for (const auto& [a, q] : frontier_set) put(b, a);
  for (const auto& [a, q] : frontier_set) put(b, q);
  putU32(b, frontier_remove.size());
  for (const auto a : frontier_remove) put(b, a);

  // Detections: pixel fraction of every label in this frame (ascending segmentation value).
  const LabelImage& labels = observation.frame->labels;
  std::vector<std::int64_t> counts;
  for (std::size_t k = 0; k < labels.size(); ++k) {
    const std::uint16_t value = labels.data()[k];
    if (value == kBackground) continue;
    if (value >= counts.size()) counts.resize(value + 1, 0);
    ++counts[value];
  }
  std::vector<std::pair<std::uint16_t, double>> detections;
  for (std::size_t v = 1; v < counts.size(); ++v)
    if (counts[v] > 0)
      detections.emplace_back(static_cast<std::uint16_t>(v),
                              static_cast<double>(counts[v]) / static_cast<double>(labels.size()));
  put(b, static_cast<std::uint16_t>(std::min<std::size_t>(detections.size(), 65535)));
  for (std::size_t k = 0; k < detections.size() && k < 65535; ++k) {
    put(b, detections[k].first);
    putF32(b, detections[k].second);
  }

  // Camera image: segmentation values (clamped to 255) at 1/stride resolution, run-length coded
  // row-major as (value u8, length u16) pairs.
  const bool same_size = labels.width() > 0 &&
                         (labels.width() + image_stride_ - 1) / image_stride_ == image_width_ &&
                         (labels.height() + image_stride_ - 1) / image_stride_ == image_height_;
  put(b, static_cast<std::uint16_t>(same_size ? image_width_ : 0));
  put(b, static_cast<std::uint16_t>(same_size ? image_height_ : 0));
  std::vector<std::pair<std::uint8_t, std::uint16_t>> runs;
  if (same_size) {
    for (int v = 0; v < image_height_; ++v)
      for (int u = 0; u < image_width_; ++u) {
        const auto value = static_cast<std::uint8_t>(
            std::min<int>(labels.at(u * image_stride_, v * image_stride_), 255));
        if (!runs.empty() && runs.back().first == value && runs.back().second < 65535)
          ++runs.back().second;
        else
          runs.emplace_back(value, 1);
      }
  }
  putU32(b, runs.size());
  for (const auto& [value, length] : runs) {
    put(b, value);
    put(b, length);
  }

  std::vector<char> length;
  putU32(length, b.size());
  bin_.write(length.data(), static_cast<std::streamsize>(length.size()));
  bin_.write(b.data(), static_cast<std::streamsize>(b.size()));
  if (!bin_) fail(directory_, "/iterations.bin: write failed");
  ++iterations_;
}

void EpisodeRecorder::finish(const Mission& mission) {
  const std::string bin_path = directory_ + "/iterations.bin";
  std::vector<char> count;
  putU32(count, static_cast<std::size_t>(iterations_));
  bin_.seekp(kCountOffset);
  bin_.write(count.data(), static_cast<std::streamsize>(count.size()));
  bin_.close();
  if (bin_.fail()) fail(bin_path, ": write failed");

  const MissionResult& r = mission.result();
  const sim::Scene& scene = mission.scene();
  const planner::SearchPlanner& planner = mission.planner();
  const GridGeometry& g = planner.occupancy().geometry();
  nlohmann::json j;
  j["format"] = "stem-episode-record";
  j["version"] = kRecordFormatVersion;
  j["scene"] = r.scene;
  j["method"] = r.method;
  j["seed"] = r.seed;
  j["grid"] = {{"origin", vec(g.origin())},
               {"resolution_m", g.resolution()},
               {"dims", {g.dims().x(), g.dims().y(), g.dims().z()}}};
  const AlignedBox& box = planner.occupancy().explorationBox();
  j["exploration_box"] = {{"min", vec(box.min)}, {"max", vec(box.max)}};
  const planner::PlannerConfig& config = planner.config();
  j["camera"] = {{"max_range_m", config.map.max_ray_length_m},
                 {"offset_B", vec(camera_offset_B_)},
                 {"hfov_rad", hfov_rad_},
                 {"vfov_rad", vfov_rad_}};
  j["image"] = {{"width", image_width_}, {"height", image_height_}, {"stride", image_stride_}};
  j["labels"] = scene.labels().names();
  j["target_label"] = scene.target_label;
  nlohmann::json targets = nlohmann::json::array();
  for (const sim::ObjectId target : scene.targets) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::size_t tri = 0; tri < scene.numTriangles(); ++tri) {
      if (scene.tags()[tri].object != target) continue;
      for (int c = 0; c < 3; ++c) {
        lo = lo.cwiseMin(scene.corner(tri, c));
        hi = hi.cwiseMax(scene.corner(tri, c));
      }
    }
    if (lo.allFinite() && hi.allFinite())
      targets.push_back({{"name", scene.object(target).name}, {"min", vec(lo)}, {"max", vec(hi)}});
  }
  j["targets"] = targets;
  j["start"] = {r3(r.start.position_W.x()), r3(r.start.position_W.y()), r3(r.start.position_W.z()),
                r3(r.start.yaw_rad)};
  j["d_max"] = d_max_;
  j["triggers"] = triggers_;
  j["outcomes"] = outcomes_;
  j["iterations"] = iterations_;
  j["iterations_file"] = "iterations.bin";
  nlohmann::json trajectory = nlohmann::json::array();
  for (const auto& row : r.trajectory)
    trajectory.push_back({r3(row.t_s), r3(row.position_W.x()), r3(row.position_W.y()),
                          r3(row.position_W.z()), r3(row.yaw_rad)});
  j["trajectory"] = trajectory;
  nlohmann::json explored = nlohmann::json::array();
  for (const auto& row : r.explored) explored.push_back({r3(row.t_s), r3(row.known_m3)});
  j["explored"] = explored;
  j["summary"] = {{"target_found", r.target_found},
                  {"time_to_target_s", r.time_to_target_s ? nlohmann::json(*r.time_to_target_s)
                                                          : nlohmann::json(nullptr)},
                  {"exploration_complete", r.exploration_complete},
                  {"exploration_time_s", r.exploration_time_s},
                  {"time_limit_s", r.time_limit_s},
                  {"path_length_m", r.path_length_m},
                  {"explored_fraction", r.explored_fraction},
                  {"box_volume_m3", box.size().prod()},
                  {"frames", r.frames},
                  {"planning_iterations", r.planning_iterations}};
  const std::string path = directory_ + "/record.json";
  std::ofstream out(path, std::ios::trunc);
  if (!out) fail(path, ": cannot open for writing");
  out << j.dump() << "\n";
  if (!out) fail(path, ": write failed");
}

}  // namespace stem::mission
