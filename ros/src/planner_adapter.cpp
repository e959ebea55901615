#include "planner_adapter.h"

#include <algorithm>

#include "stem/core/error.h"
#include "stem/planner/planner_config.h"
#include "stem/planner/search_planner.h"
#include "stem/semantics/priority_table.h"
#include "stem/sim/scene_loader.h"

namespace stem::ros1 {

namespace {

/// Priority p is label "priority_p" with priority p (segmentation value p); target p_max.
semantics::PriorityTable identityTable(int p_max) {
  std::vector<std::string> names;
  for (int p = 1; p <= p_max; ++p) names.push_back("priority_" + std::to_string(p));
  semantics::PriorityTable table(LabelSet(names), names.back(), p_max);
  for (int p = 1; p < p_max; ++p) table.set(names[static_cast<std::size_t>(p - 1)], p);
  return table;
}

}  // namespace

struct PlannerAdapter::Impl {
  planner::PlannerConfig config;
  std::unique_ptr<semantics::PriorityTable> table;  ///< the configured table (labels -> priority)
  bool priority_input = false;
  AlignedBox map_bounds, exploration_box;
  std::uint64_t seed = 0;
  Transform T_B_C = Transform::Identity();
  std::unique_ptr<planner::SearchPlanner> planner;
  std::size_t last_records = 0;
  std::vector<TrajectorySample> empty;
};

PlannerAdapter::PlannerAdapter(const PlannerParams& p) : impl_(std::make_unique<Impl>()) {
  LabelSet labels = LabelSet::defaults();
  std::string family;
  impl_->map_bounds = p.map_bounds;
  impl_->exploration_box = p.exploration_box;
  if (!p.scene.empty()) {
    const sim::Scene scene = sim::loadScene(p.scene);
    impl_->map_bounds = scene.map_bounds;
    impl_->exploration_box = scene.exploration_box;
    labels = scene.labels();
    family = scene.name;
  } else if (!p.labels_file.empty()) {
    labels = semantics::loadLabelFile(p.labels_file);
  }
  impl_->table = std::make_unique<semantics::PriorityTable>(
      semantics::PriorityTable::fromNameOrFile(p.priorities, labels, family));
  impl_->config = planner::loadMethod(p.method, family);
  if (!p.config.empty()) planner::applyOverridesFile(impl_->config, p.config, family);
  impl_->config.loop.stop_on_target = impl_->config.loop.stop_on_target || p.stop_on_target;
  impl_->config.validate();
  impl_->seed = p.seed;
  impl_->priority_input = p.priority_input;
  impl_->T_B_C = cameraMount(p.camera_offset_B);
}

PlannerAdapter::~PlannerAdapter() = default;

std::string PlannerAdapter::method() const { return impl_->config.method; }
std::string PlannerAdapter::target() const { return impl_->table->target(); }
std::size_t PlannerAdapter::labelCount() const { return impl_->table->labels().size(); }
int PlannerAdapter::pMax() const { return impl_->table->pMax(); }
bool PlannerAdapter::priorityInput() const { return impl_->priority_input; }
PriorityMask PlannerAdapter::priorityImage(const LabelImage& labels) const {
  return impl_->table->mask(labels);
}
const Transform& PlannerAdapter::T_B_C() const { return impl_->T_B_C; }
bool PlannerAdapter::started() const { return impl_->planner != nullptr; }

void PlannerAdapter::start(const CameraIntrinsics& image_camera, int stride) {
  if (impl_->planner) fail("PlannerAdapter::start: already started");
  CameraIntrinsics camera = image_camera;
  camera.max_range_m = impl_->config.map.max_ray_length_m;
  impl_->planner = std::make_unique<planner::SearchPlanner>(
      planner::configForImageStride(impl_->config, stride), impl_->map_bounds,
      impl_->exploration_box, camera, impl_->T_B_C,
      impl_->priority_input ? identityTable(impl_->table->pMax()) : *impl_->table, impl_->seed);
}

PlannerOutcome PlannerAdapter::process(const PlannerFrame& frame) {
  STEM_ASSERT(impl_->planner, "PlannerAdapter::process before start");
  planner::SensorFrame sensor;
  sensor.t_s = frame.t_s;
  sensor.depth = frame.depth;
  sensor.labels = frame.labels;
  sensor.T_W_C = frame.T_W_B * impl_->T_B_C;
  sensor.body = frame.body;
  sensor.velocity_W = frame.velocity_W;
  const planner::FrameResult result = impl_->planner->processFrame(sensor);
  PlannerOutcome out;
  out.frame = toString(result.status);
  out.message = result.message;
  const std::size_t records = impl_->planner->planningRecords().size();
  out.planned = records != impl_->last_records;
  impl_->last_records = records;
  if (!impl_->planner->frameTimings().empty()) {
    const planner::StageTimings& t = impl_->planner->frameTimings().back();
    out.timings = {t.map_ms, t.semantics_ms, t.frontier_ms, t.gain_ms, t.route_ms, t.motion_ms};
  }
  return out;
}

const std::vector<TrajectorySample>& PlannerAdapter::trajectory() const {
  return impl_->planner ? impl_->planner->trajectory().samples() : impl_->empty;
}

TrajectorySample PlannerAdapter::trajectoryAt(double t_s) const {
  return impl_->planner->trajectory().at(t_s);
}

std::string PlannerAdapter::searchState() const {
  if (!impl_->planner) return "waiting";
  if (impl_->planner->status() == planner::SearchStatus::kExplorationComplete) return "complete";
  return impl_->planner->targetFound() ? "found" : "searching";
}

bool PlannerAdapter::finished() const { return impl_->planner && impl_->planner->finished(); }

std::optional<double> PlannerAdapter::targetFoundTime() const {
  return impl_->planner ? impl_->planner->targetFoundTime() : std::nullopt;
}

int PlannerAdapter::rejectedFrames() const {
  return impl_->planner ? impl_->planner->rejectedFrames() : 0;
}

std::size_t PlannerAdapter::planningIterations() const {
  return impl_->planner ? impl_->planner->planningRecords().size() : 0;
}

PlannerView PlannerAdapter::view() const {
  PlannerView view;
  if (!impl_->planner) return view;
  const planner::SearchPlanner& planner = *impl_->planner;
  const map::OccupancyGrid& grid = planner.occupancy();
  const GridGeometry& g = grid.geometry();
  view.voxel_m = g.resolution();
  const IndexBox& box = grid.explorationIndexBox();
  if (!box.empty()) {
    for (int x = box.min.x(); x < box.max.x(); ++x)
      for (int y = box.min.y(); y < box.max.y(); ++y)
        for (int z = box.min.z(); z < box.max.z(); ++z) {
          const Index3 i(x, y, z);
          if (grid.isOccupiedAt(g.indexToAddress(i))) view.occupied.push_back(g.indexToPosition(i));
        }
  }
  const double d_max = std::max(1.0 + 1e-6, static_cast<double>(planner.config().priority.p_max));
  const auto& diffusion = planner.gain().diffusion();
  for (const auto& cluster : planner.frontiers().clusters()) {
    for (const VoxelAddress a : cluster.voxels) {
      view.frontier.push_back(g.indexToPosition(g.addressToIndex(a)));
      view.frontier_d.push_back((std::clamp(diffusion.value(a), 1.0, d_max) - 1.0) / (d_max - 1.0));
    }
  }
  for (const auto& node : planner.gain().nodes())
    view.nodes.push_back({node.position_W, node.yaw_rad, node.gain});
  for (const auto& node : planner.tour())
    view.tour.push_back({node.position_W, node.yaw_rad, node.gain});
  if (const gain::ObjectFinder* finder = planner.objectFinder()) {
    for (const auto& object : finder->objects()) view.objects.push_back(object.box_W);
  }
  return view;
}

}  // namespace stem::ros1
