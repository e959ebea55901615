// Limits at trajectory switches (issue 14): the planner replans mid-flight many times per episode;
// the commanded trajectory must stay within v_max, a_max and omega_max everywhere, including at a
// switch, where the new trajectory starts from the position, velocity and acceleration of the old
// one. Checked on the commanded trajectories of real missions of every method, at every switch:
// (1) the new trajectory equals the old one up to its start, (2) the analytic acceleration of the
// commanded (Hermite) trajectory and its speed and yaw rate stay within the limits, and (3) the
// reference the vehicle follows (old trajectory before the switch, new one after) has second
// differences at the simulator's 100 Hz step within a_max.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "stem/mission/mission.h"
#include "stem/planner/planner_config.h"
#include "stem/semantics/priority_table.h"
#include "stem/sim/scene_loader.h"

namespace stem::mission {
namespace {

struct Switch {
  double t_s = 0.0;  ///< frame time at which the vehicle got the new trajectory
  motion::Trajectory before, after;
};

struct Recorded {
  MissionResult result;
  std::vector<Switch> switches;
  MotionLimits limits;
  double start_horizon_s = 0.0;  ///< a new plan starts this long after the switch
};

Recorded fly(const std::string& scene_name, const std::string& method, double time_limit_s,
             std::uint64_t seed) {
  const sim::Scene scene = sim::loadScene(scene_name);
  const planner::PlannerConfig config = planner::loadMethod(method, scene.name);
  MissionOptions options;
  options.seed = seed;
  options.time_limit_s = time_limit_s;
  Recorded out;
  out.limits = config.motion.limits;
  out.start_horizon_s = config.loop.start_horizon_s;
  Mission* mission_ptr = nullptr;
  motion::Trajectory current;
  std::size_t records = 0;
  options.progress = [&](const MissionProgress& progress) {
    const auto& planner = mission_ptr->planner();
    if (planner.planningRecords().size() == records || planner.trajectory().empty()) return;
    records = planner.planningRecords().size();
    // Mission sends the planner's trajectory after every planning iteration that ran.
    if (!current.empty()) out.switches.push_back({progress.t_s, current, planner.trajectory()});
    current = planner.trajectory();
  };
  Mission mission(scene, config,
                  scene.name.rfind("cave", 0) == 0 ? semantics::PriorityTable::cave()
                                                   : semantics::PriorityTable::earthquake(),
                  options);
  mission_ptr = &mission;
  out.result = mission.run();
  return out;
}

/// True when t lies in a sample interval shorter than 1 ms: the splice of two trajectories can
/// leave one (the new plan's first sample a rounding error after the old one's last); its Hermite
/// acceleration is rounding noise over h^2 and moves the vehicle by less than a nanometre, so the
/// analytic check skips it and the 100 Hz check below covers it.
bool shortInterval(const motion::Trajectory& trajectory, double t) {
  const auto& samples = trajectory.samples();
  const auto next =
      std::upper_bound(samples.begin(), samples.end(), t,
                       [](double x, const motion::TrajectorySample& s) { return x < s.t_s; });
  if (next == samples.begin() || next == samples.end()) return false;
  return next->t_s - (next - 1)->t_s < 1e-3;
}

void checkSwitches(const Recorded& r, const std::string& what) {
  const double a_max = r.limits.max_acceleration_m_s2;
  const double v_max = r.limits.max_speed_m_s;
  const double w_max = r.limits.max_yaw_rate_rad_s;
  constexpr double kTolerance = 1e-6;  // relative; the limits hold by construction
  ASSERT_GT(r.switches.size(), 20u) << what << ": the mission must replan mid-flight";
  int moving_switches = 0;
  double peak_a = 0.0, peak_a_fd = 0.0;
  for (const Switch& s : r.switches) {
    if (s.before.at(s.t_s).velocity_W.norm() > 0.1) ++moving_switches;
    // (1) Continuity: the new trajectory repeats the old one from the switch to its own start.
    for (double t = s.t_s; t < s.t_s + r.start_horizon_s - 1e-9; t += 0.005) {
      if (t >= s.before.endTime()) break;
      EXPECT_LT((s.after.at(t).position_W - s.before.at(t).position_W).norm(), 1e-9)
          << what << ": the new trajectory jumps at t = " << t << " (switch at " << s.t_s << ")";
    }
    // (2) The commanded trajectory from the switch on, at 1 ms.
    for (double t = s.t_s; t < s.after.endTime(); t += 0.001) {
      if (shortInterval(s.after, t)) continue;
      const double a = s.after.accelerationAt(t).norm();
      peak_a = std::max(peak_a, a);
      EXPECT_LE(a, a_max * (1 + kTolerance)) << what << ": a = " << a << " at t = " << t;
      const motion::TrajectorySample x = s.after.at(t);
      EXPECT_LE(x.velocity_W.norm(), v_max * (1 + kTolerance)) << what << " at t = " << t;
      if (a > a_max * (1 + kTolerance)) break;  // one message per switch is enough
    }
    for (std::size_t i = 1; i < s.after.samples().size(); ++i) {
      const auto& p = s.after.samples()[i - 1];
      const auto& q = s.after.samples()[i];
      if (q.t_s <= s.t_s) continue;        // flown before the switch, on the old trajectory
      if (q.t_s - p.t_s < 1e-3) continue;  // the splice's sub-ulp interval (see shortInterval)
      EXPECT_LE(std::abs(wrapAngle(q.yaw_rad - p.yaw_rad)) / (q.t_s - p.t_s), w_max * 1.0001)
          << what << ": yaw rate between samples " << p.t_s << " (" << p.yaw_rad << ") and "
          << q.t_s << " (" << q.yaw_rad << "), switch at " << s.t_s << ", i = " << i << " of "
          << s.after.samples().size();
    }
    // (3) The vehicle's reference across the switch at the 100 Hz step: old trajectory up to the
    // switch, the new one after it.
    constexpr double dt = 0.01;
    auto reference = [&](double t) { return (t <= s.t_s ? s.before : s.after).at(t).position_W; };
    for (double t = s.t_s - 0.05; t < s.t_s + 0.5; t += dt) {
      const Vec3 a = (reference(t + dt) - 2 * reference(t) + reference(t - dt)) / (dt * dt);
      peak_a_fd = std::max(peak_a_fd, a.norm());
      EXPECT_LE(a.norm(), a_max * (1 + 1e-3)) << what << ": reference acceleration " << a.norm()
                                              << " at t = " << t << " (switch at " << s.t_s << ")";
    }
  }
  EXPECT_GT(moving_switches, 5) << what << ": some switches must happen in flight";
  EXPECT_EQ(r.result.limit_violations, 0) << what;
  std::printf("%s: %zu switches (%d in flight), peak commanded a %.4f, peak 100 Hz a %.4f m/s^2\n",
              what.c_str(), r.switches.size(), moving_switches, peak_a, peak_a_fd);
}

class SwitchLimits : public ::testing::TestWithParam<std::string> {};

TEST_P(SwitchLimits, CommandedAccelerationStaysWithinAMaxAcrossReplans) {
  const Recorded r = fly("earthquake", GetParam(), 40.0, 1);
  checkSwitches(r, GetParam() + " on earthquake");
}

INSTANTIATE_TEST_SUITE_P(Methods, SwitchLimits,
                         ::testing::Values("stem", "fuel-original", "fuel-complete", "greedy",
                                           "tsp"));

}  // namespace
}  // namespace stem::mission
