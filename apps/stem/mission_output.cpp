#include "mission_output.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "stem/core/error.h"

namespace stem::app {

namespace {

nlohmann::json latencyJson(const mission::LatencySummary& s) {
  return {{"median", s.median_ms}, {"p95", s.p95_ms}, {"max", s.max_ms}, {"count", s.count}};
}

std::ofstream openOutput(const std::string& path) {
  std::ofstream out(path);
  if (!out) fail(path, ": cannot open for writing");
  out << std::setprecision(9);
  return out;
}

}  // namespace

nlohmann::json summaryJson(const mission::MissionResult& r) {
  nlohmann::json j;
  j["scene"] = r.scene;
  j["method"] = r.method;
  j["seed"] = r.seed;
  j["target_found"] = r.target_found;
  j["time_to_target_s"] =
      r.time_to_target_s ? nlohmann::json(*r.time_to_target_s) : nlohmann::json(nullptr);
  j["exploration_complete"] = r.exploration_complete;
  j["exploration_time_s"] = r.exploration_time_s;
  j["time_limit_s"] = r.time_limit_s;
  j["path_length_m"] = r.path_length_m;
  j["collisions"] = r.collisions;
  j["limit_violations"] = r.limit_violations;
  nlohmann::json violations = nlohmann::json::array();
  for (const auto& v : r.violations) {
    violations.push_back({{"kind", sim::toString(v.kind)},
                          {"t_begin_s", v.t_begin_s},
                          {"t_end_s", v.t_end_s},
                          {"peak", v.peak},
                          {"limit", v.limit}});
  }
  j["violation_events"] = violations;
  nlohmann::json contacts = nlohmann::json::array();
  for (const auto& c : r.collision_events) {
    contacts.push_back({{"t_s", c.t_s},
                        {"object", c.object_name},
                        {"position", {c.position_W.x(), c.position_W.y(), c.position_W.z()}}});
  }
  j["collision_events"] = contacts;
  j["max_speed_m_s"] = r.max_speed_m_s;
  j["max_acceleration_m_s2"] = r.max_acceleration_m_s2;
  j["max_yaw_rate_rad_s"] = r.max_yaw_rate_rad_s;
  j["explored_fraction"] = r.explored_fraction;
  j["frames"] = r.frames;
  // Only when there were any, so fault-free episode records keep their keys.
  if (r.rejected_frames > 0) j["rejected_frames"] = r.rejected_frames;
  if (r.depth_only_frames > 0) j["depth_only_frames"] = r.depth_only_frames;
  j["planning_iterations"] = r.planning_iterations;
  if (r.exploration_only) j["exploration_only"] = true;  // absent in search missions
  j["plans_near_unknown"] = r.plans_near_unknown;
  j["planning_ms"] = latencyJson(r.planning);
  j["iteration_ms"] = latencyJson(r.iteration);
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [name, s] : r.stages) stages[name] = latencyJson(s);
  j["stage_ms"] = stages;
  nlohmann::json seen = nlohmann::json::object();
  for (const auto& [label, t] : r.first_seen_s) seen[label] = t;
  j["first_seen_s"] = seen;
  j["wall_time_s"] = r.wall_time_s;
  j["voxel_memory_mb"] = static_cast<double>(r.voxel_memory_bytes) / 1e6;
  j["real_time_factor"] = r.wall_time_s > 0 ? r.exploration_time_s / r.wall_time_s : 0.0;
  j["start"] = {r.start.position_W.x(), r.start.position_W.y(), r.start.position_W.z(),
                r.start.yaw_rad};
  return j;
}

TopdownData topdownData(const mission::Mission& mission) {
  const auto& planner = mission.planner();
  const auto& grid = planner.occupancy();
  const auto& geometry = grid.geometry();
  const AlignedBox& box = grid.explorationBox();
  const IndexBox ib = geometry.indexBoxOf(box);
  TopdownData d;
  d.title = mission.result().scene + " / " + mission.result().method + " / seed " +
            std::to_string(mission.result().seed);
  d.x_min = geometry.indexToPosition(ib.min).x() - 0.5 * geometry.resolution();
  d.y_min = geometry.indexToPosition(ib.min).y() - 0.5 * geometry.resolution();
  d.nx = ib.max.x() - ib.min.x();
  d.ny = ib.max.y() - ib.min.y();
  d.x_max = d.x_min + d.nx * geometry.resolution();
  d.y_max = d.y_min + d.ny * geometry.resolution();
  d.cells.assign(static_cast<std::size_t>(std::max(0, d.nx)) * std::max(0, d.ny), 0);
  // Column state: occupied if any occupied voxel above the lowest layer (the ground), else free if
  // any free voxel, else unknown.
  for (int x = ib.min.x(); x < ib.max.x(); ++x) {
    for (int y = ib.min.y(); y < ib.max.y(); ++y) {
      unsigned char state = 0;
      for (int z = ib.min.z(); z < ib.max.z(); ++z) {
        const Index3 i(x, y, z);
        if (grid.isOccupied(i) && z > ib.min.z() + 1) {
          state = 2;
          break;
        }
        if (grid.isFree(i)) state = 1;
      }
      d.cells[static_cast<std::size_t>(y - ib.min.y()) * d.nx + (x - ib.min.x())] = state;
    }
  }
  for (const auto& cluster : planner.frontiers().clusters()) {
    for (const VoxelAddress a : cluster.voxels) {
      const Vec3 p = geometry.indexToPosition(geometry.addressToIndex(a));
      d.frontiers.push_back({p.x(), p.y()});
    }
  }
  d.p_max = static_cast<int>(planner.config().priority.p_max);
  planner.priorities().forEachObserved(ib, [&](const Index3& i, float p) {
    const Vec3 w = geometry.indexToPosition(i);
    d.priorities.push_back({w.x(), w.y(), static_cast<int>(std::lround(p))});
  });
  for (const auto& row : mission.result().trajectory) {
    d.trajectory.push_back({row.position_W.x(), row.position_W.y(), row.t_s});
  }
  d.start = {mission.result().start.position_W.x(), mission.result().start.position_W.y()};
  const sim::Scene& scene = mission.scene();
  for (const sim::ObjectId target : scene.targets) {
    Vec3 sum = Vec3::Zero();
    int n = 0;
    for (std::size_t t = 0; t < scene.numTriangles(); ++t) {
      if (scene.tags()[t].object != target) continue;
      for (int k = 0; k < 3; ++k) sum += scene.corner(t, k);
      n += 3;
    }
    if (n > 0) d.targets.push_back({sum.x() / n, sum.y() / n});
  }
  d.target_found = mission.result().target_found;
  return d;
}

void writeMissionOutputs(const mission::Mission& mission, const std::string& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) fail(directory, ": cannot create the output directory: ", ec.message());
  const mission::MissionResult& r = mission.result();
  {
    std::ofstream out = openOutput(directory + "/summary.json");
    out << summaryJson(r).dump(2) << "\n";
  }
  {
    std::ofstream out = openOutput(directory + "/trajectory.csv");
    out << "t_s,x_m,y_m,z_m,yaw_rad,vx_m_s,vy_m_s,vz_m_s\n";
    for (const auto& row : r.trajectory) {
      out << row.t_s << "," << row.position_W.x() << "," << row.position_W.y() << ","
          << row.position_W.z() << "," << row.yaw_rad << "," << row.velocity_W.x() << ","
          << row.velocity_W.y() << "," << row.velocity_W.z() << "\n";
    }
  }
  {
    std::ofstream out = openOutput(directory + "/timings.csv");
    out << "iteration,t_s,trigger,outcome,stage,ms,clusters,nodes\n";
    int k = 0;
    for (const auto& rec : mission.planner().planningRecords()) {
      const std::pair<const char*, double> stages[] = {
          {"map", rec.timings.map_ms},           {"semantics", rec.timings.semantics_ms},
          {"frontier", rec.timings.frontier_ms}, {"gain", rec.timings.gain_ms},
          {"route", rec.timings.route_ms},       {"motion", rec.timings.motion_ms},
          {"total", rec.timings.total_ms()}};
      for (const auto& [stage, ms] : stages) {
        out << k << "," << rec.t_s << "," << planner::toString(rec.trigger) << ","
            << planner::toString(rec.outcome) << "," << stage << "," << ms << "," << rec.clusters
            << "," << rec.nodes << "\n";
      }
      ++k;
    }
  }
  {
    std::ofstream out = openOutput(directory + "/explored.csv");
    out << "t_s,known_m3,known_fraction\n";
    for (const auto& row : r.explored)
      out << row.t_s << "," << row.known_m3 << "," << row.known_fraction << "\n";
  }
  writeTopdownPng(topdownData(mission), directory + "/topdown.png");
}

}  // namespace stem::app
