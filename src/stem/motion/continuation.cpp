#include "stem/motion/continuation.h"

#include <utility>
#include <vector>

namespace stem::motion {
namespace {
/// Speeds below this count as rest, and velocities closer than this as continuous [m/s].
constexpr double kSameVelocityM_S = 1e-6;
/// Length of the hover trajectory that holds position [s] (it hovers on after its end).
constexpr double kHoverDurationS = 1.0;
}  // namespace

MotionStart continuationStart(const Trajectory& current, double t_s, double horizon_s,
                              const MotionStart& vehicle) {
  if (current.empty()) return vehicle;
  const double t0 = t_s + horizon_s;
  const TrajectorySample s = current.at(t0);
  return {t0, s.position_W, s.velocity_W, s.yaw_rad, current.accelerationAt(t0)};
}

bool continuesFrom(const Trajectory& next, const MotionStart& start) {
  return !next.empty() &&
         (next.samples().front().velocity_W - start.velocity_W).norm() < kSameVelocityM_S;
}

Trajectory splice(const Trajectory& current, const Trajectory& next, double start_t_s,
                  double horizon_s) {
  std::vector<TrajectorySample> samples;
  if (!current.empty() && start_t_s > current.startTime()) {
    const double keep_from = start_t_s - horizon_s - kKeepBeforeNowS;
    const Trajectory kept = current.truncatedAt(start_t_s);
    for (const auto& s : kept.samples()) {
      if (s.t_s >= keep_from && s.t_s < start_t_s) samples.push_back(s);
    }
  }
  for (const auto& s : next.samples()) {
    if (samples.empty() || s.t_s > samples.back().t_s) samples.push_back(s);
  }
  return Trajectory(std::move(samples));
}

std::optional<Trajectory> continueWith(const Trajectory& current, const Trajectory& next,
                                       const MotionStart& start, double horizon_s) {
  if (!continuesFrom(next, start)) return std::nullopt;
  return splice(current, next, start.t_s, horizon_s);
}

std::optional<Trajectory> hold(const Trajectory& current, const MotionStart& start,
                               double horizon_s, const TrajectoryConfig& config,
                               const SegmentFreeFn& is_free) {
  if (!current.empty() && start.velocity_W.norm() > kSameVelocityM_S) {
    const Trajectory brake = planTrajectory(start, {}, start.yaw_rad, config, is_free);
    return continueWith(current, brake, start, horizon_s);
  }
  const Trajectory hover(
      {TrajectorySample{start.t_s, start.position_W, Vec3::Zero(), start.yaw_rad, 0.0},
       TrajectorySample{start.t_s + kHoverDurationS, start.position_W, Vec3::Zero(), start.yaw_rad,
                        0.0}});
  return splice(current, hover, start.t_s, horizon_s);
}

}  // namespace stem::motion
