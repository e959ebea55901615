// The trajectory the SearchPlanner commands (search_planner.h): collision checks of the current
// one, commanding the next one (spliced on by motion/continuation.h), holding position, and the
// motion along a path under an unknown-space rule.

#include "stem/motion/continuation.h"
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
    if (!occupancy_->isSegmentClear(previous, s.position_W, map::RayBlocking::kInflated))
      return true;
    travelled += (s.position_W - previous).norm();
    previous = s.position_W;
    if (travelled > config_.loop.collision_check_distance_m) break;
  }
  return false;
}

bool SearchPlanner::command(std::optional<motion::Trajectory> next, double start_t_s) {
  if (!next) return false;
  trajectory_ = std::move(*next);
  trajectory_start_s_ = start_t_s;
  return true;
}

void SearchPlanner::holdPosition(const motion::MotionStart& start) {
  command(motion::hold(trajectory_, start, config_.loop.start_horizon_s, config_.motion,
                       [this](const Vec3& a, const Vec3& b) { return segmentFree(a, b); }),
          start.t_s);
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
  if (path_rule != motion::UnknownPolicy::kClear || motion::continuesFrom(next, start)) return next;
  // The entry from the current velocity may pass near unknown space that the path avoids: only
  // that unavoidable part (the braking distance plus one corner blend) is relaxed.
  const double braking_m_s2 =
      config_.motion.limits.max_acceleration_m_s2 * config_.motion.acceleration_share;
  const double v0 = start.velocity_W.norm();
  next = motionUnder(path_rule, v0 * v0 / (2 * braking_m_s2) + config_.motion.corner_blend_m);
  rule_used = "clear-after-entry";
  if (motion::continuesFrom(next, start)) return next;
  rule_used = std::string(motion::toString(motion::UnknownPolicy::kBlocked));
  return motionUnder(motion::UnknownPolicy::kBlocked, 0.0);
}

}  // namespace stem::planner
