#include "stem/sim/episode.h"

#include <gtest/gtest.h>

#include <cmath>

#include "stem/core/error.h"
#include "stem/sim/scene_generators.h"

namespace stem::sim {
namespace {

CameraIntrinsics smallCamera() {
  CameraIntrinsics c;
  c.width = 160;
  c.height = 120;
  c.fx = c.fy = 100.0;
  c.cx = 79.5;
  c.cy = 59.5;
  return c;
}

TEST(Trajectory, WaypointsRespectLimitsAndArrive) {
  const std::vector<Pose> waypoints = {
      {Vec3(0, 0, 1), 0.0}, {Vec3(3, 0, 1), 0.0}, {Vec3(3, 0.2, 1), 2.5}, {Vec3(3, 4, 1.5), -2.0}};
  const Trajectory traj = Trajectory::throughWaypoints(waypoints, 0.0, 0.5, 0.5, 0.7);
  Vehicle vehicle(VehicleConfig{}, waypoints[0]);
  vehicle.setTrajectory(traj);
  while (vehicle.state().t_s < traj.endTime() + 0.5) vehicle.step(0.01);
  EXPECT_TRUE(vehicle.violations().empty())
      << toString(vehicle.violations()[0].kind) << " " << vehicle.violations()[0].peak;
  EXPECT_LT((vehicle.state().position_W - waypoints.back().position_W).norm(), 1e-9);
  EXPECT_NEAR(wrapAngle(vehicle.state().yaw_rad - waypoints.back().yaw_rad), 0.0, 1e-9);
  const double polyline = 3.0 + 0.2 + Vec2(3.8, 0.5).norm();
  EXPECT_NEAR(vehicle.pathLength(), polyline, 1e-6);
  // Rest-to-rest 3 m at 0.5 m/s with 0.5 m/s^2 ramps: 3 / 0.5 + 1 = 7 s for the first segment.
  EXPECT_NEAR(traj.at(7.0).position_W.x(), 3.0, 1e-9);
  EXPECT_LT(traj.at(6.9).position_W.x(), 3.0);
}

TEST(Vehicle, RecordsEveryLimitViolation) {
  // 1 m/s along x for 2 s, then a 2 rad/s spin for 1 s.
  std::vector<TrajectorySample> samples;
  for (int k = 0; k <= 200; ++k)
    samples.push_back({k * 0.01, Vec3(k * 0.01, 0, 1), Vec3(1, 0, 0), 0.0, 0.0});
  for (int k = 1; k <= 100; ++k)
    samples.push_back({2.0 + k * 0.01, Vec3(2, 0, 1), Vec3::Zero(), 0.02 * k, 2.0});
  Vehicle vehicle(VehicleConfig{}, Pose{Vec3(0, 0, 1), 0.0});
  vehicle.setTrajectory(Trajectory(samples));
  for (int k = 0; k < 400; ++k) vehicle.step(0.01);
  int velocity = 0, yaw = 0, accel = 0;
  for (const auto& v : vehicle.violations()) {
    if (v.kind == LimitKind::kVelocity) {
      ++velocity;
      EXPECT_NEAR(v.t_begin_s, 0.01, 1e-9);
      EXPECT_NEAR(v.t_end_s, 2.0, 1e-9);
      EXPECT_NEAR(v.peak, 1.0, 1e-6);
    }
    if (v.kind == LimitKind::kYawRate) {
      ++yaw;
      EXPECT_NEAR(v.peak, 2.0, 1e-6);
      EXPECT_NEAR(v.t_end_s, 3.0, 1e-9);
    }
    accel += v.kind == LimitKind::kAcceleration;
  }
  EXPECT_EQ(velocity, 1);
  EXPECT_EQ(yaw, 1);
  EXPECT_GE(accel, 2);  // the instant start and stop
}

TEST(Vehicle, LagConvergesAndBadInputThrows) {
  VehicleConfig config;
  config.lag_time_constant_s = 0.2;
  Vehicle vehicle(config, Pose{Vec3::Zero(), 0.0});
  vehicle.setTrajectory(Trajectory({{0.0, Vec3(0.1, 0, 0), Vec3::Zero(), 0.0, 0.0}}));
  for (int k = 0; k < 200; ++k) vehicle.step(0.01);
  EXPECT_NEAR(vehicle.state().position_W.x(), 0.1, 1e-4);
  EXPECT_THROW(vehicle.step(0.0), Error);
  EXPECT_THROW(Trajectory({{1.0, Vec3::Zero(), Vec3::Zero(), 0, 0},
                           {1.0, Vec3::Zero(), Vec3::Zero(), 0, 0}}),
               Error);
  EXPECT_THROW(Trajectory({{0.0, Vec3(std::nan(""), 0, 0), Vec3::Zero(), 0, 0}}), Error);
  EXPECT_THROW(Vehicle(config, Pose{Vec3(0, 0, std::nan("")), 0.0}), Error);
  config.limits.max_speed_m_s = -1;
  EXPECT_THROW(Vehicle(config, Pose{}), Error);
}

/// A 1 x 1 m labelled square (object mode) facing -x at x = 4, camera flying towards it.
Scene squareScene() {
  Scene scene;
  scene.name = "square";
  const ObjectId target = scene.addObject({"sign", scene.labelValue("human")});
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(-kPi / 2, Vec3::UnitY()).toRotationMatrix();
  T.translation() = Vec3(4, 0, 1);
  scene.addMesh(target, makePlane(Vec2(1, 1)), T);
  scene.targets.push_back(target);
  const ObjectId wall = scene.addObject({"wall", scene.labelValue("wall")});
  scene.addMesh(wall, makeBox(Vec3(0.2, 4, 2)), Transform(Eigen::Translation3d(1.5, 3, 1)));
  scene.map_bounds = {Vec3(-2, -5, 0), Vec3(6, 5, 3)};
  scene.exploration_box = scene.map_bounds;
  scene.start = Pose{Vec3(0, 0, 1), 0.0};
  return scene;
}

EpisodeConfig testConfig() {
  EpisodeConfig config;
  config.intrinsics = smallCamera();
  config.T_B_C = cameraMount(Vec3::Zero());
  config.time_limit_s = 30;
  return config;
}

TEST(Episode, LambdaDetectionMatchesGeometry) {
  const Scene scene = squareScene();
  EpisodeConfig config = testConfig();
  config.lambda_min = 0.1;
  Episode episode(scene, config);
  // Constant 0.5 m/s towards the square (after a 1 s ramp) : distance 4 - x(t).
  const EpisodeMetrics m = episode.run(makeWaypointPlanner({Pose{Vec3(3.0, 0, 1), 0.0}}));
  ASSERT_TRUE(m.target_found);
  // fraction = (f / d)^2 / (w h) >= 0.1  <=>  d <= f / sqrt(0.1 w h) = 2.282 m  <=>  x >= 1.718 m;
  // x(t) = 0.25 + 0.5 (t - 1) on the cruise part -> t = 3.936 s. One frame is 1/15 s.
  EXPECT_NEAR(m.time_to_target_s, 3.936, 0.15);
  // t* is the first frame at or above lambda.
  for (const auto& [t, f] : m.target_fraction) {
    if (t < m.time_to_target_s) {
      EXPECT_LT(f, 0.1);
    }
  }
  EXPECT_TRUE(m.exploration_finished);
  EXPECT_NEAR(m.path_length_m, 3.0, 1e-6);
  EXPECT_TRUE(m.collisions.empty());
  EXPECT_TRUE(m.violations.empty());
  EXPECT_EQ(m.status, EpisodeStatus::kExplorationFinished);
}

TEST(Episode, CollisionsAreCountedOncePerContact) {
  const Scene scene = squareScene();
  Episode episode(scene, testConfig());
  // Through the wall at x = 1.5 (y in [1, 5]) and back: two contacts.
  const EpisodeMetrics m = episode.run(makeWaypointPlanner(
      {Pose{Vec3(0, 3, 1), 0.0}, Pose{Vec3(3, 3, 1), 0.0}, Pose{Vec3(0, 3, 1), 0.0}}));
  ASSERT_EQ(m.collisions.size(), 2u);
  EXPECT_EQ(m.collisions[0].object_name, "wall");
  // Sphere radius 0.2 touches the wall face x = 1.4 when the centre reaches x = 1.2.
  EXPECT_NEAR(m.collisions[0].position_W.x(), 1.2, 0.01);
  EXPECT_NEAR(m.collisions[1].position_W.x(), 1.8, 0.01);
}

TEST(Episode, DeterministicEarthquakeRunWithNoise) {
  const Scene scene = builtinScene("earthquake");
  EpisodeConfig config = testConfig();
  config.intrinsics = CameraIntrinsics{};
  config.intrinsics.width = 212;
  config.intrinsics.height = 120;
  config.intrinsics.fx = config.intrinsics.fy = 427.75729 / 4;
  config.intrinsics.cx = 422.86578 / 4;
  config.intrinsics.cy = 242.46154 / 4;
  config.camera_rate_hz = 5;
  config.render.noise.depth_noise_std_per_m2 = 0.005;
  config.render.noise.label_confusion_probability = 0.01;
  config.seed = 42;
  config.time_limit_s = 120;
  config.stop_when_found = true;
  // South of wall_2 and pillar_3, round the south end of wall_1, then look at the human.
  const std::vector<Pose> route = {{Vec3(-4.5, -4.5, 1.0), 0.1},
                                   {Vec3(3.8, -4.0, 1.0), 1.5},
                                   {Vec3(4.0, -1.5, 1.0), 1.5},
                                   {Vec3(5.6, -1.2, 1.0), 1.8}};
  // What the planner sees: the sum of the valid depths of every frame.
  std::vector<double> seen;
  auto run = [&](std::uint64_t seed) {
    config.seed = seed;
    Episode episode(scene, config);
    double volume = 0;
    const PlannerCallback scripted = makeWaypointPlanner(route);
    seen.clear();
    return episode.run(
        [&](const Observation& obs) {
          double sum = 0;
          for (const float d : obs.frame->depth.pixels()) sum += std::isfinite(d) ? d : 0.0;
          seen.push_back(sum);
          return scripted(obs);
        },
        [&](double) { return volume += 1.0; });
  };
  const EpisodeMetrics a = run(42);
  const std::vector<double> seen_a = seen;
  const EpisodeMetrics b = run(42);
  const std::vector<double> seen_b = seen;
  const EpisodeMetrics c = run(43);
  const std::vector<double> seen_c = seen;
  EXPECT_TRUE(a.target_found) << a.summary();
  EXPECT_EQ(a.status, EpisodeStatus::kTargetFound);
  EXPECT_TRUE(a.collisions.empty()) << a.collisions.front().object_name;
  EXPECT_EQ(a.time_to_target_s, b.time_to_target_s);
  EXPECT_EQ(a.path_length_m, b.path_length_m);
  EXPECT_EQ(a.target_fraction, b.target_fraction);
  EXPECT_EQ(a.explored_volume, b.explored_volume);
  EXPECT_EQ(seen_a, seen_b);
  EXPECT_NE(seen_a, seen_c);  // the noise depends on the seed
  // Success is ground truth: the target fraction is measured before the sensor noise.
  EXPECT_EQ(a.target_fraction, c.target_fraction);
  EXPECT_FALSE(a.explored_volume.empty());
  EXPECT_NEAR(a.explored_volume[1].first - a.explored_volume[0].first, 1.0, 1e-9);
}

TEST(Episode, PoseNoiseAffectsObservationsOnly) {
  const Scene scene = squareScene();
  EpisodeConfig config = testConfig();
  config.pose_noise_position_std_m = 0.05;
  config.pose_noise_yaw_std_rad = 0.02;
  config.seed = 3;
  Episode episode(scene, config);
  double max_error = 0;
  const PlannerCallback scripted = makeWaypointPlanner({Pose{Vec3(1.0, 0, 1), 0.0}});
  const EpisodeMetrics m = episode.run([&](const Observation& obs) {
    max_error = std::max(max_error, (obs.pose.position_W - obs.state.position_W).norm());
    EXPECT_LT((obs.T_W_C.translation() - obs.pose.toTransform() * Vec3::Zero()).norm(), 1e-12);
    Observation truth = obs;  // plan from the true pose: the flight must then be noise-free
    truth.pose = obs.state.pose();
    return scripted(truth);
  });
  EXPECT_GT(max_error, 0.01);
  EXPECT_LT(max_error, 0.5);
  EXPECT_NEAR(m.path_length_m, 1.0, 1e-6);
}

TEST(Episode, PoseDriftGrowsWithTimeAndIsDeterministic) {
  const Scene scene = squareScene();
  EpisodeConfig config = testConfig();
  config.pose_drift_position_m_per_sqrt_s = 0.05;
  config.pose_drift_yaw_rad_per_sqrt_s = 0.01;
  config.time_limit_s = 20;
  auto errors = [&](std::uint64_t seed) {
    config.seed = seed;
    Episode episode(scene, config);
    std::vector<double> out;
    episode.run([&](const Observation& obs) {
      out.push_back((obs.pose.position_W - obs.state.position_W).norm());
      return PlannerCommand{};
    });
    return out;
  };
  const std::vector<double> a = errors(5), b = errors(5), c = errors(6);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  ASSERT_GT(a.size(), 100u);
  EXPECT_EQ(a.front(), 0.0) << "the drift starts at zero";
  // A random walk: the error wanders (not white noise); after 20 s its std is 0.05 * sqrt(20) =
  // 0.22 m per axis, so it is well above the first frames' error and below a metre.
  double late = 0;
  for (std::size_t i = a.size() / 2; i < a.size(); ++i) late = std::max(late, a[i]);
  EXPECT_GT(late, 0.02);
  EXPECT_LT(late, 2.0);
  for (std::size_t i = 1; i < a.size(); ++i) {
    EXPECT_LT(std::abs(a[i] - a[i - 1]), 0.1) << "a drift moves a little per frame";
  }
}

TEST(Episode, FaultFreeEpisodeIgnoresTheFaultStreams) {
  // With every fault off, the episode must not depend on the seed at all (nothing is drawn).
  const Scene scene = squareScene();
  EpisodeConfig config = testConfig();
  auto run = [&](std::uint64_t seed) {
    config.seed = seed;
    Episode episode(scene, config);
    std::vector<float> depths;
    episode.run([&](const Observation& obs) {
      depths.insert(depths.end(), obs.frame->depth.pixels().begin(),
                    obs.frame->depth.pixels().end());
      return PlannerCommand{};
    });
    return depths;
  };
  EXPECT_EQ(run(1), run(2));
}

TEST(Episode, FrameTimesAreWholeNanoseconds) {
  // The clock counts integer nanoseconds: frame k of a 15 Hz camera on the 100 Hz step is at step
  // round(k * 100 / 15), time (step * 10'000'000 ns) / 1e9. A ROS stamp (sec, nsec) carries each
  // exactly, which step * 0.01 would not (1.4000000000000001 s is no whole nanosecond).
  const Scene scene = squareScene();
  EpisodeConfig config = testConfig();
  config.time_limit_s = 3.0;
  Episode episode(scene, config);
  std::vector<double> times;
  episode.run([&](const Observation& o) {
    times.push_back(o.t_s);
    return PlannerCommand{};
  });
  ASSERT_GE(times.size(), 40u);
  for (std::size_t k = 0; k < times.size(); ++k) {
    const auto step = std::llround(static_cast<double>(k) * 100.0 / config.camera_rate_hz);
    const std::int64_t ns = step * 10'000'000;
    EXPECT_EQ(times[k], static_cast<double>(ns) / 1e9) << "frame " << k;
    EXPECT_EQ(std::llround(times[k] * 1e9), ns);
  }
}

TEST(Episode, BadConfigIsAnError) {
  const Scene scene = squareScene();
  EpisodeConfig config = testConfig();
  config.camera_rate_hz = 1000;  // faster than the 100 Hz step
  EXPECT_THROW(Episode(scene, config), Error);
  config = testConfig();
  config.lambda_min = 0;
  EXPECT_THROW(Episode(scene, config), Error);
  config = testConfig();
  config.pose_noise_yaw_std_rad = -1;
  EXPECT_THROW(Episode(scene, config), Error);
  config = testConfig();
  config.pose_drift_position_m_per_sqrt_s = std::nan("");
  EXPECT_THROW(Episode(scene, config), Error);
  config = testConfig();
  config.sim_step_s = 1.0 / 3000.0;  // not a whole number of nanoseconds
  try {
    Episode bad(scene, config);
    FAIL() << "accepted sim_step_s = 1/3000 s";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sim_step_s"), std::string::npos) << e.what();
  }
  Scene empty;
  EXPECT_THROW(Episode(empty, testConfig()), Error);
  Episode ok(scene, testConfig());
  EXPECT_THROW(ok.run(PlannerCallback{}), Error);
}

}  // namespace
}  // namespace stem::sim
