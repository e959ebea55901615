#pragma once
// Episode recorder: a compact, versioned per-planning-iteration record of a mission for the
// browser viewer (`stem view`). It observes the planner through its public read-only accessors
// (MissionOptions::observer) and never changes the mission. Format: docs/viewer.md.
//
//   EpisodeRecorder recorder("out/run/record");
//   options.observer = recorder.observer();
//   Mission mission(scene, config, table, options);
//   mission.run();
//   recorder.finish(mission);   // writes record.json; iterations.bin is streamed during the run
//
// Per planning iteration it stores the body pose, explored volume, stage timings, trigger and
// outcome, the planner nodes (best viewpoint per cluster with its gain), the tour, the goal,
// label detections (pixel fraction per label), changes of the occupied voxels and of the frontier
// voxels with their diffused priority D (deltas against the previous iteration), and the semantic
// camera image at low resolution (run-length coded). Deterministic for a deterministic mission.
//
// Thread-safety: none; one recorder per mission.

#include <cstdint>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "stem/core/grid.h"
#include "stem/core/paged_array.h"
#include "stem/planner/search_planner.h"
#include "stem/sim/episode.h"

namespace stem::mission {

class Mission;

/// Version of the record format (record.json "version" and the iterations.bin header).
inline constexpr int kRecordFormatVersion = 1;

struct RecorderOptions {
  /// The camera image is stored at most this wide [px] (integer down-sampling of the rendered
  /// label image); >= 8.
  int image_max_width_px = 160;
  void validate() const;
};

class EpisodeRecorder {
 public:
  /// Creates `directory` (and parents); throws stem::Error naming it when it cannot be created or
  /// iterations.bin cannot be opened.
  explicit EpisodeRecorder(std::string directory, RecorderOptions options = {});
  ~EpisodeRecorder();
  EpisodeRecorder(const EpisodeRecorder&) = delete;
  EpisodeRecorder& operator=(const EpisodeRecorder&) = delete;

  /// The callback to put into MissionOptions::observer (it refers to this recorder).
  std::function<void(const sim::Observation&, const planner::SearchPlanner&, bool)> observer();
  /// Called after every frame; records an iteration when `planned`.
  void observe(const sim::Observation& observation, const planner::SearchPlanner& planner,
               bool planned);
  /// Closes iterations.bin and writes record.json (scene, grid, camera, labels, targets,
  /// trajectory, explored volume, summary). Throws stem::Error naming the file on write errors.
  void finish(const Mission& mission);

  int iterations() const { return iterations_; }
  const std::string& directory() const { return directory_; }

 private:
  void start(const sim::Observation& observation, const planner::SearchPlanner& planner);
  void recordIteration(const sim::Observation& observation, const planner::SearchPlanner& planner);
  std::uint8_t code(std::vector<std::string>& table, const std::string& name);

  std::string directory_;
  RecorderOptions options_;
  std::ofstream bin_;
  bool started_ = false;
  int iterations_ = 0;
  GridGeometry geometry_;
  double d_max_ = 8.0;                 ///< D quantisation range [1, d_max]
  PagedArray<std::uint8_t> occupied_;  ///< per voxel: occupied as of the last recorded iteration
  IndexBox dirty_;  ///< voxels the frames since the last iteration may have changed
  /// Frontier voxels with quantised D as of the last recorded iteration, ascending address.
  std::vector<std::pair<std::uint32_t, std::uint8_t>> frontier_;
  std::vector<std::string> triggers_, outcomes_;
  Vec3 camera_offset_B_ = Vec3::Zero();  ///< camera position in the body frame [m]
  double hfov_rad_ = 0.0, vfov_rad_ = 0.0;
  int image_width_ = 0, image_height_ = 0, image_stride_ = 1;
  std::vector<char> buffer_;  ///< scratch for one iteration
};

}  // namespace stem::mission
