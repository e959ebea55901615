// The short safety protocol of the test suite (issue 14): a few short episodes of the paper scenes
// for stem and fuel-complete, fault-free and with every sensor fault of the robustness preset at
// once. Any contact with the true geometry or any excess of v_max, a_max or omega_max fails the
// suite. (The full protocols: stem bench --preset paper / generalisation / robustness.)

#include <gtest/gtest.h>

#include <string>

#include "stem/mission/mission.h"
#include "stem/planner/planner_config.h"
#include "stem/semantics/priority_table.h"
#include "stem/sim/scene_loader.h"

namespace stem::mission {
namespace {

struct Case {
  const char* scene;
  const char* method;
  const char* fault;
};

class SafetyProtocol : public ::testing::TestWithParam<Case> {};

TEST_P(SafetyProtocol, NoContactNoLimitViolation) {
  const Case c = GetParam();
  const sim::Scene scene = sim::loadScene(c.scene);
  const planner::PlannerConfig config = planner::loadMethod(c.method, scene.name);
  MissionOptions options;
  options.seed = 3;
  options.time_limit_s = 25.0;  // simulated; the suite's budget for all cases is < 60 s of wall
  options.start_disc_radius_m = 0.3;
  options.start_yaw_range_rad = 0.2;
  const FaultProfile profile = faultProfile(c.fault);
  options.noise = profile.sensor;
  options.pose_noise = profile.pose;
  Mission mission(scene, config,
                  scene.name.rfind("cave", 0) == 0 ? semantics::PriorityTable::cave()
                                                   : semantics::PriorityTable::earthquake(),
                  options);
  const MissionResult& r = mission.run();
  const std::string what = std::string(c.method) + " on " + c.scene + " with faults " + c.fault;
  EXPECT_GT(r.path_length_m, 2.0) << what << ": the vehicle should have flown";
  EXPECT_EQ(r.collisions, 0) << what;
  for (const auto& e : r.collision_events) {
    ADD_FAILURE() << what << ": contact with " << e.object_name << " at t = " << e.t_s << " ("
                  << e.position_W.transpose() << ")";
  }
  EXPECT_EQ(r.limit_violations, 0) << what;
  for (const auto& v : r.violations) {
    ADD_FAILURE() << what << ": " << sim::toString(v.kind) << " " << v.peak << " > " << v.limit
                  << " at t = " << v.t_begin_s;
  }
  EXPECT_EQ(r.rejected_frames, 0) << what << ": the simulator's frames are well formed";
}

INSTANTIATE_TEST_SUITE_P(ShortProtocol, SafetyProtocol,
                         ::testing::Values(Case{"earthquake", "stem", "none"},
                                           Case{"earthquake", "fuel-complete", "none"},
                                           Case{"cave", "stem", "none"},
                                           Case{"cave", "fuel-complete", "none"},
                                           Case{"earthquake", "stem", "all"},
                                           Case{"cave", "fuel-complete", "all"}),
                         [](const ::testing::TestParamInfo<Case>& case_info) {
                           std::string name = std::string(case_info.param.scene) + "_" +
                                              case_info.param.method + "_" + case_info.param.fault;
                           for (char& ch : name) {
                             if (ch == '-') ch = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace stem::mission
