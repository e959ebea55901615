#include "stem/motion/trajectory.h"

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"
#include "stem/motion/yaw_profile.h"

namespace stem::motion {

void TrajectoryConfig::validate() const {
  limits.validate("TrajectoryConfig.limits");
  checkField(sample_period_s > 0 && sample_period_s <= 1.0, "TrajectoryConfig", "sample_period_s",
             sample_period_s, "must be in (0, 1] s");
  checkField(corner_blend_m >= 0 && std::isfinite(corner_blend_m), "TrajectoryConfig",
             "corner_blend_m", corner_blend_m, "must be >= 0");
  checkField(path_step_m > 0 && path_step_m <= 0.5, "TrajectoryConfig", "path_step_m", path_step_m,
             "must be in (0, 0.5] m");
  checkField(acceleration_share > 0 && acceleration_share <= std::sqrt(0.5), "TrajectoryConfig",
             "acceleration_share", acceleration_share, "must be in (0, 0.7071]");
  checkField(look_ahead_s >= 0 && std::isfinite(look_ahead_s), "TrajectoryConfig", "look_ahead_s",
             look_ahead_s, "must be >= 0");
  checkField(relax_time_s >= 0 && std::isfinite(relax_time_s), "TrajectoryConfig", "relax_time_s",
             relax_time_s, "must be >= 0");
  checkField(pass_tolerance_m > 0 && pass_tolerance_m <= 1.0, "TrajectoryConfig",
             "pass_tolerance_m", pass_tolerance_m, "must be in (0, 1] m");
  checkField(normal_share > 0 && normal_share < 1.0, "TrajectoryConfig", "normal_share",
             normal_share, "must be in (0, 1)");
}

// ---------------------------------------------------------------------------------------------
// Trajectory

Trajectory::Trajectory(std::vector<TrajectorySample> samples) : samples_(std::move(samples)) {
  for (std::size_t i = 1; i < samples_.size(); ++i) {
    STEM_ASSERT(samples_[i].t_s > samples_[i - 1].t_s, "trajectory samples must increase in time");
  }
}

TrajectorySample Trajectory::at(double t_s) const {
  STEM_ASSERT(!samples_.empty(), "Trajectory::at on an empty trajectory");
  if (t_s <= samples_.front().t_s) {
    TrajectorySample s = samples_.front();
    s.t_s = t_s;
    return s;
  }
  if (t_s >= samples_.back().t_s) {
    TrajectorySample s = samples_.back();
    s.t_s = t_s;
    s.velocity_W.setZero();
    s.yaw_rate_rad_s = 0.0;
    return s;
  }
  const auto next = std::upper_bound(samples_.begin(), samples_.end(), t_s,
                                     [](double t, const TrajectorySample& s) { return t < s.t_s; });
  const TrajectorySample& b = *next;
  const TrajectorySample& a = *(next - 1);
  const double h = b.t_s - a.t_s;
  const double x = (t_s - a.t_s) / h;
  // Cubic Hermite on position with the sample velocities as tangents.
  const double h00 = 2 * x * x * x - 3 * x * x + 1, h10 = x * x * x - 2 * x * x + x;
  const double h01 = -2 * x * x * x + 3 * x * x, h11 = x * x * x - x * x;
  const double d00 = (6 * x * x - 6 * x) / h, d10 = 3 * x * x - 4 * x + 1;
  const double d01 = (-6 * x * x + 6 * x) / h, d11 = 3 * x * x - 2 * x;
  TrajectorySample s;
  s.t_s = t_s;
  s.position_W =
      h00 * a.position_W + h10 * h * a.velocity_W + h01 * b.position_W + h11 * h * b.velocity_W;
  s.velocity_W = d00 * a.position_W + d10 * a.velocity_W + d01 * b.position_W + d11 * b.velocity_W;
  const double dyaw = wrapAngle(b.yaw_rad - a.yaw_rad);
  s.yaw_rad = wrapAngle(a.yaw_rad + x * dyaw);
  s.yaw_rate_rad_s = dyaw / h;
  return s;
}

Vec3 Trajectory::accelerationAt(double t_s) const {
  STEM_ASSERT(!samples_.empty(), "Trajectory::accelerationAt on an empty trajectory");
  if (t_s < samples_.front().t_s || t_s >= samples_.back().t_s) return Vec3::Zero();
  const auto next = std::upper_bound(samples_.begin(), samples_.end(), t_s,
                                     [](double t, const TrajectorySample& s) { return t < s.t_s; });
  const TrajectorySample& b = *next;
  const TrajectorySample& a = *(next - 1);
  const double h = b.t_s - a.t_s;
  const double x = (t_s - a.t_s) / h;
  // Second derivative of the cubic Hermite used by at().
  const double e00 = (12 * x - 6) / (h * h), e10 = (6 * x - 4) / h;
  const double e01 = (6 - 12 * x) / (h * h), e11 = (6 * x - 2) / h;
  return e00 * a.position_W + e10 * a.velocity_W + e01 * b.position_W + e11 * b.velocity_W;
}

double Trajectory::length() const {
  double total = 0.0;
  for (std::size_t i = 1; i < samples_.size(); ++i) {
    total += (samples_[i].position_W - samples_[i - 1].position_W).norm();
  }
  return total;
}

Trajectory Trajectory::truncatedAt(double t_s) const {
  if (samples_.empty() || t_s >= endTime()) return *this;
  std::vector<TrajectorySample> kept;
  for (const auto& s : samples_) {
    if (s.t_s < t_s) kept.push_back(s);
  }
  kept.push_back(at(t_s));
  return Trajectory(std::move(kept));
}

TrajectoryExtremes measureExtremes(const Trajectory& trajectory) {
  TrajectoryExtremes out;
  const auto& s = trajectory.samples();
  for (std::size_t i = 0; i < s.size(); ++i) {
    out.max_speed_m_s = std::max(out.max_speed_m_s, s[i].velocity_W.norm());
    if (i == 0) continue;
    const double dt = s[i].t_s - s[i - 1].t_s;
    out.max_acceleration_m_s2 =
        std::max(out.max_acceleration_m_s2, (s[i].velocity_W - s[i - 1].velocity_W).norm() / dt);
    out.max_yaw_rate_rad_s =
        std::max(out.max_yaw_rate_rad_s, std::abs(wrapAngle(s[i].yaw_rad - s[i - 1].yaw_rad)) / dt);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Planning

namespace {

constexpr double kSamePointM = 1e-6;

/// Dense geometric path: points about `path_step_m` apart; `stop` marks corners that are not
/// blended (the vehicle must be at rest there).
struct DensePath {
  std::vector<Vec3> points;
  std::vector<bool> stop;

  void add(const Vec3& p, bool must_stop) {
    if (!points.empty() && (points.back() - p).norm() < kSamePointM) {
      stop.back() = stop.back() || must_stop;
      return;
    }
    points.push_back(p);
    stop.push_back(must_stop);
  }
  void addLine(const Vec3& a, const Vec3& b, double step) {
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int i = 1; i <= n; ++i) add(a + (b - a) * (static_cast<double>(i) / n), false);
  }
};

Vec3 bezier(const Vec3& a, const Vec3& p, const Vec3& c, double tau) {
  return (1 - tau) * (1 - tau) * a + 2 * tau * (1 - tau) * p + tau * tau * c;
}

/// Samples the quadratic blend a -> (control p) -> c; empty when `is_free` rejects it.
std::vector<Vec3> blendSamples(const Vec3& a, const Vec3& p, const Vec3& c, double step,
                               const SegmentFreeFn& is_free) {
  const double approx_length = (p - a).norm() + (c - p).norm();
  const int n = std::max(4, static_cast<int>(std::ceil(approx_length / step)));
  std::vector<Vec3> out;
  out.reserve(n);
  for (int i = 1; i <= n; ++i) out.push_back(bezier(a, p, c, static_cast<double>(i) / n));
  // Check the blend as a coarse polyline (8 chords): the curve lies in the triangle (a, p, c),
  // whose sides a-p and p-c are already known to be free.
  Vec3 from = a;
  for (int i = 1; i <= 8; ++i) {
    const Vec3 to = bezier(a, p, c, i / 8.0);
    if (!is_free(from, to)) return {};
    from = to;
  }
  return out;
}

DensePath buildDensePath(const std::vector<Vec3>& corners, std::size_t stop_corner,
                         const TrajectoryConfig& config, const SegmentFreeFn& is_free) {
  DensePath path;
  path.add(corners.front(), false);
  Vec3 cursor = corners.front();
  for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
    const Vec3& p = corners[i];
    const Vec3 in = p - corners[i - 1];
    const Vec3 out = corners[i + 1] - p;
    const Vec3 u_in = in.normalized(), u_out = out.normalized();
    const double turn = std::acos(std::clamp(u_in.dot(u_out), -1.0, 1.0));
    if (turn < 1e-3 && i != stop_corner) continue;  // straight through: no corner
    if (i == stop_corner) {
      path.addLine(cursor, p, config.path_step_m);
      path.stop.back() = true;
      cursor = p;
      continue;
    }
    double d = std::min({config.corner_blend_m, 0.5 * in.norm(), 0.5 * out.norm()});
    std::vector<Vec3> blend;
    // A reversal cannot be blended; shrink the blend until the curve is free.
    for (int attempt = 0; attempt < 3 && d > 0.02 && turn < kPi - 1e-3; ++attempt, d *= 0.5) {
      blend = blendSamples(p - d * u_in, p, p + d * u_out, config.path_step_m, is_free);
      if (!blend.empty()) break;
    }
    if (blend.empty()) {
      path.addLine(cursor, p, config.path_step_m);
      path.stop.back() = true;
      cursor = p;
      continue;
    }
    const Vec3 blend_start = p - d * u_in;
    path.addLine(cursor, blend_start, config.path_step_m);
    for (const Vec3& q : blend) path.add(q, false);
    cursor = p + d * u_out;
  }
  path.addLine(cursor, corners.back(), config.path_step_m);
  return path;
}

void requireFinite(const Vec3& v, const char* what) {
  if (!v.allFinite()) fail("planTrajectory: ", what, " is not finite");
}

void checkPlanInput(const MotionStart& start, const std::vector<Vec3>& waypoints,
                    double goal_yaw_rad, const TrajectoryConfig& config) {
  config.validate();
  requireFinite(start.position_W, "start position");
  requireFinite(start.velocity_W, "start velocity");
  if (!std::isfinite(start.yaw_rad) || !std::isfinite(goal_yaw_rad) || !std::isfinite(start.t_s)) {
    fail("planTrajectory: start time, start yaw or goal yaw is not finite");
  }
  for (const Vec3& w : waypoints) requireFinite(w, "a waypoint");
}

/// The corner points of a plan: the start, an optional braking prefix along the current
/// velocity, then the waypoints (duplicates dropped).
struct Corners {
  std::vector<Vec3> points;
  std::size_t stop_corner = 0;  ///< a corner where the vehicle must be at rest (0 = none)
  double start_speed = 0.0;     ///< speed kept at the start [m/s] (0 when no prefix fits)
};

Corners planCorners(const MotionStart& start, const std::vector<Vec3>& waypoints,
                    const TrajectoryConfig& config, double a_t, const SegmentFreeFn& is_free) {
  const double v0 = std::min(start.velocity_W.norm(), config.limits.max_speed_m_s);
  Corners corners;
  corners.points.push_back(start.position_W);
  std::vector<Vec3> rest;
  for (const Vec3& w : waypoints) {
    const Vec3& last = rest.empty() ? start.position_W : rest.back();
    if ((w - last).norm() > kSamePointM) rest.push_back(w);
  }
  if (v0 > 1e-3) {
    const Vec3 direction = start.velocity_W.normalized();
    const double stopping_m = v0 * v0 / (2 * a_t);
    // Preferred: brake distance plus a blend; fallback: exactly the braking distance, ending at
    // rest there (no blend needed).
    const Vec3 long_prefix = start.position_W + direction * (stopping_m + config.corner_blend_m);
    const Vec3 short_prefix = start.position_W + direction * stopping_m;
    if (is_free(start.position_W, long_prefix) &&
        (rest.empty() || is_free(long_prefix, rest.front()))) {
      corners.points.push_back(long_prefix);
      corners.start_speed = v0;
    } else if (is_free(start.position_W, short_prefix) &&
               (rest.empty() || is_free(short_prefix, rest.front()))) {
      corners.points.push_back(short_prefix);
      corners.stop_corner = corners.points.size() - 1;
      corners.start_speed = v0;
    }
  }
  corners.points.insert(corners.points.end(), rest.begin(), rest.end());
  return corners;
}

/// Speed and time at each point of a dense path: the curvature and corner-stop limits, then the
/// forward (acceleration) and backward (braking) passes at a_t; constant acceleration between
/// points.
struct SpeedProfile {
  std::vector<double> ds;  ///< ds[k] = length of the step k-1 -> k [m] (ds[0] = 0)
  std::vector<double> v;   ///< speed at each point [m/s]
  std::vector<double> t;   ///< time of each point from the start [s]
};

SpeedProfile speedProfile(const DensePath& path, double start_speed, const MotionLimits& limits,
                          double a_t, double a_n) {
  const std::size_t n = path.points.size();
  // A turn sharper than this between two dense steps stops the vehicle there [rad].
  constexpr double kStopTurnRad = 0.5;
  // 0.1% below v_max leaves room for the end-residual correction of the integrated positions.
  std::vector<double> v_limit(n, 0.999 * limits.max_speed_m_s);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (path.stop[k]) {
      v_limit[k] = 0.0;
      continue;
    }
    const Vec3 a = path.points[k] - path.points[k - 1];
    const Vec3 b = path.points[k + 1] - path.points[k];
    const double turn = std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
    if (turn > kStopTurnRad) {
      v_limit[k] = 0.0;
    } else if (turn > 1e-9) {
      const double curvature = turn / (0.5 * (a.norm() + b.norm()));
      v_limit[k] = std::min(v_limit[k], std::sqrt(a_n / curvature));
    }
  }
  v_limit.back() = 0.0;
  SpeedProfile profile;
  std::vector<double>& ds = profile.ds;
  ds.assign(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) ds[k] = (path.points[k] - path.points[k - 1]).norm();
  std::vector<double>& v = profile.v;
  v = v_limit;
  v[0] = start_speed;
  for (std::size_t k = 1; k < n; ++k)
    v[k] = std::min(v[k], std::sqrt(v[k - 1] * v[k - 1] + 2 * a_t * ds[k]));
  for (std::size_t k = n - 1; k-- > 1;)
    v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2 * a_t * ds[k + 1]));
  // A start speed the path cannot absorb (only when the braking prefix was blocked) is capped.
  v[0] = std::min(v[0], std::sqrt(v[1] * v[1] + 2 * a_t * ds[1]));

  // A step between two rests (two corner stops a step apart) accelerates for its first half and
  // brakes for its second half.
  std::vector<double>& t = profile.t;
  t.assign(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) {
    const double mean_speed = 0.5 * (v[k - 1] + v[k]);
    t[k] = t[k - 1] + (mean_speed > 0 ? ds[k] / mean_speed : 2 * std::sqrt(ds[k] / a_t));
  }
  STEM_ASSERT(std::isfinite(t.back()), "non-finite trajectory duration");
  return profile;
}

/// Sample times: a uniform grid of period dt plus the exact times of the corner stops, so no
/// sample interval straddles a stop (where the direction of motion changes at rest). anchors[i]
/// is the dense point a sample is pinned to (a stop or the end), or n when it is not anchored.
void sampleTimes(const DensePath& path, const SpeedProfile& profile, double dt,
                 std::vector<double>& times, std::vector<std::size_t>& anchors) {
  const std::size_t n = path.points.size();
  std::vector<std::pair<double, std::size_t>> stops;
  for (std::size_t j = 1; j + 1 < n; ++j) {
    if (path.stop[j] && profile.v[j] == 0.0) stops.emplace_back(profile.t[j], j);
  }
  stops.emplace_back(profile.t.back(), n - 1);
  std::size_t next_stop = 0;
  for (int i = 1;; ++i) {
    const double grid = i * dt;
    while (next_stop < stops.size() && stops[next_stop].first <= grid + 1e-4) {
      if (times.empty() || stops[next_stop].first > times.back() + 1e-9) {
        times.push_back(stops[next_stop].first);
        anchors.push_back(stops[next_stop].second);
      }
      ++next_stop;
    }
    if (next_stop == stops.size()) break;
    if (times.empty() || grid > times.back() + 1e-4) {
      times.push_back(grid);
      anchors.push_back(n);  // not anchored
    }
  }
}

/// Appends the samples of the motion along `path` (after the start sample already in `samples`).
void appendPathSamples(const DensePath& path, const SpeedProfile& profile, double t0_s, double a_t,
                       double dt, std::vector<TrajectorySample>& samples) {
  const std::size_t n = path.points.size();
  const std::vector<double>& ds = profile.ds;
  const std::vector<double>& v = profile.v;
  const std::vector<double>& t = profile.t;
  // Unit tangents at the dense points (mean of the adjacent segment directions), so that the
  // velocity direction turns smoothly between points instead of jumping at each one. At a
  // corner stop the speed is zero and each side keeps its own segment direction.
  std::vector<Vec3> direction(n);
  for (std::size_t j = 1; j < n; ++j) direction[j] = (path.points[j] - path.points[j - 1]) / ds[j];
  std::vector<Vec3> tangent(n);
  tangent[0] = direction[1];
  tangent[n - 1] = direction[n - 1];
  for (std::size_t j = 1; j + 1 < n; ++j) {
    const Vec3 mean = direction[j] + direction[j + 1];
    tangent[j] = mean.norm() > 1e-9 ? mean.normalized() : direction[j + 1];
  }
  std::vector<double> times;
  std::vector<std::size_t> anchors;
  sampleTimes(path, profile, dt, times, anchors);
  std::size_t k = 0;
  std::size_t leg_begin = samples.size() - 1;  // index in `samples` of the last anchored sample
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double ti = times[i];
    while (k + 2 < n && t[k + 1] <= ti) ++k;
    const double tau = ti - t[k];
    const double h = t[k + 1] - t[k];
    double s = 0.0, speed = 0.0;
    if (v[k] + v[k + 1] > 0) {
      const double acc = (v[k + 1] - v[k]) / h;
      s = v[k] * tau + 0.5 * acc * tau * tau;
      speed = v[k] + acc * tau;
    } else if (tau < 0.5 * h) {  // rest-to-rest step: accelerate ...
      s = 0.5 * a_t * tau * tau;
      speed = a_t * tau;
    } else {  // ... then brake
      const double left = h - tau;
      s = ds[k + 1] - 0.5 * a_t * left * left;
      speed = a_t * left;
    }
    s = std::clamp(s, 0.0, ds[k + 1]);
    const Vec3& d = direction[k + 1];
    const Vec3 from = path.stop[k] ? d : tangent[k];
    const Vec3 to = path.stop[k + 1] ? d : tangent[k + 1];
    const Vec3 heading = (from + (to - from) * (s / ds[k + 1])).normalized();
    TrajectorySample sample;
    sample.t_s = t0_s + ti;
    sample.velocity_W = anchors[i] < n ? Vec3(Vec3::Zero()) : Vec3(heading * std::max(0.0, speed));
    // Positions integrate the velocities (trapezoid rule) rather than following the dense
    // polyline, so that every sample pair is consistent and the Hermite interpolation between
    // them has no acceleration spikes. The integrated curve stays within a fraction of a
    // millimetre of the polyline; at every stop and at the end the residual to the exact point
    // is spread linearly over the leg (a tiny constant velocity offset).
    const TrajectorySample& prev = samples.back();
    sample.position_W =
        prev.position_W + 0.5 * (prev.velocity_W + sample.velocity_W) * (sample.t_s - prev.t_s);
    samples.push_back(sample);
    if (anchors[i] < n) {
      const std::size_t leg_end = samples.size() - 1;
      const Vec3 residual = path.points[anchors[i]] - samples[leg_end].position_W;
      const double leg_t0 = samples[leg_begin].t_s;
      const double span = samples[leg_end].t_s - leg_t0;
      for (std::size_t j = leg_begin + 1; j <= leg_end && span > 0; ++j) {
        samples[j].position_W += residual * ((samples[j].t_s - leg_t0) / span);
        if (j < leg_end) samples[j].velocity_W += residual / span;
      }
      samples[leg_end].position_W = path.points[anchors[i]];
      leg_begin = leg_end;
    }
  }
}

/// Yaw: look at the point look_ahead_s ahead; during the last relax_time_s turn to the goal. The
/// final turn starts early enough to reach the goal yaw at omega_max by the end of the path.
void applyYawProfile(const std::vector<Vec3>& corners, double goal_yaw_rad,
                     const TrajectoryConfig& config, std::vector<TrajectorySample>& samples) {
  const double omega = config.limits.max_yaw_rate_rad_s;
  const double path_end = samples.back().t_s;
  double relax_s = config.relax_time_s;
  if (samples.size() >= 2) {
    const Vec3 last_leg = samples.back().position_W - samples.front().position_W;
    if (last_leg.head<2>().norm() > 0.05) {
      const Vec3 final_direction = corners.back() - corners[corners.size() - 2];
      const double final_heading = std::atan2(final_direction.y(), final_direction.x());
      relax_s = std::max(relax_s, angleDistance(final_heading, goal_yaw_rad) / omega);
    }
  }
  std::size_t ahead = 0;
  double desired = samples.front().yaw_rad;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const double ti = samples[i].t_s;
    while (ahead + 1 < samples.size() && samples[ahead + 1].t_s <= ti + config.look_ahead_s)
      ++ahead;
    const Vec3 look = samples[ahead].position_W - samples[i].position_W;
    if (ti >= path_end - relax_s) {
      desired = goal_yaw_rad;
    } else if (look.head<2>().norm() > 0.05) {
      desired = std::atan2(look.y(), look.x());
    }
    samples[i].yaw_rad =
        stepYaw(samples[i - 1].yaw_rad, desired, omega * (ti - samples[i - 1].t_s));
  }
  // Hover and finish the turn if the path was too short for it.
  finishYawAtRest(samples, goal_yaw_rad, omega, config.sample_period_s);
}

}  // namespace

Trajectory planTrajectory(const MotionStart& start, const std::vector<Vec3>& waypoints,
                          double goal_yaw_rad, const TrajectoryConfig& config,
                          const SegmentFreeFn& is_free) {
  checkPlanInput(start, waypoints, goal_yaw_rad, config);
  const double a_t = config.acceleration_share * config.limits.max_acceleration_m_s2;
  const double a_n = a_t;
  const Corners corners = planCorners(start, waypoints, config, a_t, is_free);

  std::vector<TrajectorySample> samples;
  samples.push_back({start.t_s, start.position_W,
                     corners.start_speed > 0 ? start.velocity_W : Vec3::Zero(),
                     wrapAngle(start.yaw_rad), 0.0});
  if (corners.points.size() >= 2) {
    const DensePath path = buildDensePath(corners.points, corners.stop_corner, config, is_free);
    const SpeedProfile profile = speedProfile(path, corners.start_speed, config.limits, a_t, a_n);
    appendPathSamples(path, profile, start.t_s, a_t, config.sample_period_s, samples);
  }
  applyYawProfile(corners.points, goal_yaw_rad, config, samples);
  return Trajectory(std::move(samples));
}

}  // namespace stem::motion
