#include "sim_adapter.h"

#include <cmath>

#include "stem/mission/mission.h"
#include "stem/motion/trajectory.h"
#include "stem/planner/planner_config.h"
#include "stem/sim/episode.h"
#include "stem/sim/scene_loader.h"

namespace stem::ros1 {

struct SimAdapter::Impl {
  sim::Scene scene;
  std::string method;
  sim::EpisodeConfig episode;
  CameraIntrinsics full_camera;
  int stride = 1;
};

SimAdapter::SimAdapter(const SimParams& p) : impl_(std::make_unique<Impl>()) {
  impl_->scene = sim::loadScene(p.scene);
  planner::PlannerConfig config = planner::loadMethod(p.method, impl_->scene.name);
  if (!p.config.empty()) planner::applyOverridesFile(config, p.config, impl_->scene.name);
  config.validate();
  mission::MissionOptions options;
  options.seed = p.seed;
  options.time_limit_s = p.time_limit_s;
  options.stop_on_target = p.stop_on_target;
  options.camera_rate_hz = p.camera_rate_hz;
  impl_->episode = mission::episodeConfig(config, options);
  impl_->stride = mission::renderStride(config, options);
  impl_->full_camera = options.camera;
  impl_->method = config.method;
}

SimAdapter::~SimAdapter() = default;

std::string SimAdapter::sceneName() const { return impl_->scene.name; }
std::string SimAdapter::method() const { return impl_->method; }
const CameraIntrinsics& SimAdapter::fullCamera() const { return impl_->full_camera; }
int SimAdapter::stride() const { return impl_->stride; }

SimResult SimAdapter::run(const std::function<SimCommand(const SimFrame&)>& planner) {
  sim::Episode episode(impl_->scene, impl_->episode);
  const sim::EpisodeMetrics m = episode.run([&](const sim::Observation& observation) {
    SimFrame frame;
    frame.t_s = observation.t_s;
    frame.pose = observation.pose;
    frame.velocity_W = observation.state.velocity_W;
    frame.depth = &observation.frame->depth;
    frame.labels = &observation.frame->labels;
    SimCommand command = planner(frame);
    sim::PlannerCommand out;
    if (command.trajectory && !command.trajectory->empty()) {
      // Same reference as Mission: the planner's samples, evaluated by motion::Trajectory.
      auto shared = std::make_shared<const motion::Trajectory>(std::move(*command.trajectory));
      out.trajectory = sim::Trajectory([shared](double t) { return shared->at(t); },
                                       shared->startTime(), shared->endTime());
    }
    out.exploration_finished = command.finished;
    return out;
  });
  SimResult r;
  r.status = sim::toString(m.status);
  r.target_found = m.target_found;
  if (m.target_found) r.time_to_target_s = m.time_to_target_s;
  r.exploration_finished = m.exploration_finished;
  if (m.exploration_finished) r.exploration_time_s = m.exploration_time_s;
  r.sim_time_s = m.sim_time_s;
  r.frames = m.frames;
  r.path_length_m = m.path_length_m;
  r.collisions = static_cast<int>(m.collisions.size());
  return r;
}

}  // namespace stem::ros1
