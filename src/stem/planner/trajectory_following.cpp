// The trajectory the SearchPlanner commands (search_planner.h): collision checks of the current
// one, splicing in the next one without a velocity jump, holding position, and the motion along a
// path under an unknown-space rule.

#include "stem/planner/path_planning.h"
#include "stem/planner/search_planner.h"

namespace stem::planner {

bool SearchPlanner::segmentFree(const Vec3& a_W, const Vec3& b_W) const {
  return isExecutableSegment(*occupancy_, a_W, b_W);
}

bool SearchPlanner::trajectoryCollides(double t_s) const {
  const auto& samples = trajectory_.samples();
  double travelled = 0.0;
  Vec3 previous = trajectory_.at(t_s).position_W;
  for (const auto& s : samples) {
    if (s.t_s <= t_s) continue;
    if (!occupancy_->isSegmentClear(previous, s.position_W, RayBlocking::kInflated)) return true;
    travelled += (s.position_W - previous).norm();
    previous = s.position_W;
    if (travelled > config_.loop.collision_check_distance_m) break;
  }
  return false;
}

void SearchPlanner::adoptTrajectory(const motion::Trajectory& next, double start_t_s) {
  std::vector<motion::TrajectorySample> samples;
  if (!trajectory_.empty() && start_t_s > trajectory_.startTime()) {
    // Keep the part of the current trajectory that is still ahead of "now" (start_t_s minus the
    // horizon) up to the start of the new plan, so the vehicle's reference is continuous.
    const double keep_from = start_t_s - config_.loop.start_horizon_s - 0.1;
    const motion::Trajectory current = trajectory_.truncatedAt(start_t_s);
    for (const auto& s : current.samples()) {
      if (s.t_s >= keep_from && s.t_s < start_t_s) samples.push_back(s);
    }
  }
  for (const auto& s : next.samples()) {
    if (samples.empty() || s.t_s > samples.back().t_s) samples.push_back(s);
  }
  trajectory_ = motion::Trajectory(std::move(samples));
  trajectory_start_s_ = start_t_s;
}

bool SearchPlanner::continuesFrom(const motion::Trajectory& next,
                                  const motion::MotionStart& start) {
  return !next.empty() && (next.samples().front().velocity_W - start.velocity_W).norm() < 1e-6;
}

void SearchPlanner::holdPosition(const motion::MotionStart& start) {
  motion::Trajectory hold(
      {motion::TrajectorySample{start.t_s, start.position_W, Vec3::Zero(), start.yaw_rad, 0.0},
       motion::TrajectorySample{start.t_s + 1.0, start.position_W, Vec3::Zero(), start.yaw_rad,
                                0.0}});
  // A hold must not jump: if the vehicle is moving, brake along the current trajectory instead.
  if (!trajectory_.empty() && start.velocity_W.norm() > 1e-6) {
    const motion::Trajectory brake =
        motion::planTrajectory(start, {}, start.yaw_rad, config_.motion,
                               [this](const Vec3& a, const Vec3& b) { return segmentFree(a, b); });
    if (continuesFrom(brake, start)) adoptTrajectory(brake, start.t_s);
    return;
  }
  adoptTrajectory(hold, start.t_s);
}

motion::Trajectory SearchPlanner::motionAlong(const motion::MotionStart& start,
                                              const std::vector<motion::MotionLeg>& legs,
                                              motion::UnknownPolicy path_rule,
                                              std::string& rule_used) const {
  // Segments within entry_m of the start may only avoid unknown space (relaxed), all others
  // are checked under `rule`.
  const auto motionUnder = [&](motion::UnknownPolicy rule, double entry_m) {
    return motion::planMotion(
        start, legs, config_.motion, [this, rule, entry_m, &start](const Vec3& a, const Vec3& b) {
          const bool in_entry =
              (a - start.position_W).norm() <= entry_m && (b - start.position_W).norm() <= entry_m;
          return isExecutableSegment(*occupancy_, a, b,
                                     in_entry ? motion::UnknownPolicy::kBlocked : rule);
        });
  };
  rule_used = std::string(motion::toString(path_rule));
  motion::Trajectory next = motionUnder(path_rule, 0.0);
  if (path_rule != motion::UnknownPolicy::kClear || continuesFrom(next, start)) return next;
  // The entry from the current velocity may pass near unknown space that the path avoids: only
  // that unavoidable part (the braking distance plus one corner blend) is relaxed.
  const double braking_m_s2 =
      config_.motion.limits.max_acceleration_m_s2 * config_.motion.acceleration_share;
  const double v0 = start.velocity_W.norm();
  next = motionUnder(path_rule, v0 * v0 / (2 * braking_m_s2) + config_.motion.corner_blend_m);
  rule_used = "clear-after-entry";
  if (continuesFrom(next, start)) return next;
  rule_used = std::string(motion::toString(motion::UnknownPolicy::kBlocked));
  return motionUnder(motion::UnknownPolicy::kBlocked, 0.0);
}

}  // namespace stem::planner
