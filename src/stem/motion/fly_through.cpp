#include "stem/motion/fly_through.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "stem/core/error.h"
#include "stem/motion/yaw_profile.h"

namespace stem::motion {
namespace {

constexpr double kSamePointM = 1e-6;
constexpr double kMovingSpeed = 1e-3;      ///< [m/s] below this the start counts as at rest
constexpr double kStraightTurnRad = 1e-4;  ///< corners turning less are flown straight
constexpr double kReversalRad = kPi - 0.05;
constexpr double kMaxEntryTurnRad = 2.6;  ///< sharper entries brake straight first instead
constexpr double kCheckChordM = 0.1;      ///< blends are checked with is_free as chords this long
constexpr double kMinSampleGapS = 2e-3;   ///< grid samples this close to an anchor are dropped
constexpr double kSpeedHeadroom = 0.998;  ///< planned speeds stay this fraction below v_max
constexpr double kYawHeadroom = 0.999;    ///< the yaw plan uses this fraction of omega_max
constexpr double kMinCeilingMS = 1e-3;    ///< slowest speed ceiling tried for a yaw turn
constexpr int kAccelerationAttempts = 6;  ///< plans with 0.97, 0.97 * 0.9, ... of a_max
const double kInf = std::numeric_limits<double>::infinity();

/// A corner of the polyline to fly.
struct Corner {
  Vec3 p = Vec3::Zero();
  int pass = -1;       ///< leg whose viewpoint is passed here (-1: none)
  bool stop = false;   ///< the vehicle must be at rest here
  bool entry = false;  ///< the blend here starts at the previous corner (the start)
};

/// Dense geometric path about path_step_m apart. Step j (points j-1 -> j, j >= 1) has length
/// ds[j] and unit headings from[j] / to[j] at its ends (exact curve tangents; the velocity
/// direction is interpolated between them along the step).
struct DensePath {
  std::vector<Vec3> points;
  std::vector<double> ds;
  std::vector<Vec3> from, to;
  std::vector<char> stop;
  std::vector<int> pass;

  explicit DensePath(const Vec3& start) { append(start, 0.0, Vec3::Zero(), Vec3::Zero()); }
  std::size_t size() const { return points.size(); }
  void append(const Vec3& p, double length, const Vec3& f, const Vec3& t) {
    points.push_back(p);
    ds.push_back(length);
    from.push_back(f);
    to.push_back(t);
    stop.push_back(0);
    pass.push_back(-1);
  }
  void add(const Vec3& p, const Vec3& heading_from, const Vec3& heading_to) {
    const double length = (p - points.back()).norm();
    if (length < kSamePointM) return;
    append(p, length, heading_from, heading_to);
  }
  void addLine(const Vec3& b, double step) {
    const Vec3 a = points.back();
    const double length = (b - a).norm();
    if (length < kSamePointM) return;
    const Vec3 d = (b - a) / length;
    const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
    for (int i = 1; i <= n; ++i) add(a + (b - a) * (static_cast<double>(i) / n), d, d);
  }
};

Vec3 bezier(const Vec3& a, const Vec3& p, const Vec3& c, double tau) {
  return (1 - tau) * (1 - tau) * a + 2 * tau * (1 - tau) * p + tau * tau * c;
}
Vec3 bezierTangent(const Vec3& a, const Vec3& p, const Vec3& c, double tau) {
  return (2 * (1 - tau) * (p - a) + 2 * tau * (c - p)).normalized();
}

/// True when the quadratic blend a -> (control p) -> c is free, checked as short chords.
bool blendFree(const Vec3& a, const Vec3& p, const Vec3& c, const SegmentFreeFn& is_free) {
  const double approx_length = (p - a).norm() + (c - p).norm();
  const int m = std::max(8, static_cast<int>(std::ceil(approx_length / kCheckChordM)));
  Vec3 from = a;
  for (int i = 1; i <= m; ++i) {
    const Vec3 to = bezier(a, p, c, static_cast<double>(i) / m);
    if (!is_free(from, to)) return false;
    from = to;
  }
  return true;
}

/// Appends the blend (its start must be the path's last point); the point at tau = 1/2 is
/// marked as passing viewpoint `pass` (when >= 0).
void addBlend(DensePath& path, const Vec3& a, const Vec3& p, const Vec3& c, double step, int pass) {
  const double approx_length = (p - a).norm() + (c - p).norm();
  int n = std::max(4, static_cast<int>(std::ceil(approx_length / step)));
  n += n % 2;
  for (int i = 1; i <= n; ++i) {
    const double t0 = static_cast<double>(i - 1) / n, t1 = static_cast<double>(i) / n;
    const std::size_t before = path.size();
    path.add(bezier(a, p, c, t1), bezierTangent(a, p, c, t0), bezierTangent(a, p, c, t1));
    if (2 * i == n && pass >= 0 && path.size() > before) path.pass.back() = pass;
  }
}

/// The dense path through `corners`; nullopt when a required check fails (an entry blend or a
/// virtual corner's leg is not free).
std::optional<DensePath> buildDensePath(const std::vector<Corner>& corners,
                                        const TrajectoryConfig& config,
                                        const SegmentFreeFn& is_free) {
  const double step = config.path_step_m;
  DensePath path(corners.front().p);
  for (std::size_t j = 1; j + 1 < corners.size(); ++j) {
    const Corner& corner = corners[j];
    const Vec3& p = corner.p;
    const Vec3 in = p - corners[j - 1].p, out = corners[j + 1].p - p;
    const Vec3 u_in = in.normalized(), u_out = out.normalized();
    const double turn = std::acos(std::clamp(u_in.dot(u_out), -1.0, 1.0));
    const auto stopHere = [&] {
      path.addLine(p, step);
      path.stop.back() = 1;
      if (corner.pass >= 0) path.pass.back() = corner.pass;
    };
    if (corner.entry) {
      // Curve from the start (tangent: the start velocity) into the leg towards corner j + 1;
      // the corner itself is virtual, so everything flown is checked.
      if (turn > kMaxEntryTurnRad) return std::nullopt;
      if (turn < kStraightTurnRad) {
        if (!is_free(corners[j - 1].p, p) || !is_free(p, corners[j + 1].p)) return std::nullopt;
        path.addLine(p, step);
        continue;
      }
      const double d_out = std::min(in.norm(), 0.5 * out.norm());
      const Vec3 a = corners[j - 1].p, c = p + d_out * u_out;
      if (!blendFree(a, p, c, is_free) || !is_free(c, corners[j + 1].p)) return std::nullopt;
      addBlend(path, a, p, c, step, -1);
      continue;
    }
    if (corner.stop) {
      stopHere();
      continue;
    }
    if (turn < kStraightTurnRad) {
      path.addLine(p, step);
      if (corner.pass >= 0) path.pass.back() = corner.pass;
      continue;
    }
    double d = std::min({config.corner_blend_m, 0.5 * in.norm(), 0.5 * out.norm()});
    if (corner.pass >= 0)
      d = std::min(d, 2.0 * config.pass_tolerance_m / std::max(std::sin(0.5 * turn), 1e-9));
    bool blended = false;
    for (int attempt = 0; attempt < 4 && d >= 0.01 && turn < kReversalRad; ++attempt, d *= 0.5) {
      if (!blendFree(p - d * u_in, p, p + d * u_out, is_free)) continue;
      path.addLine(p - d * u_in, step);
      addBlend(path, p - d * u_in, p, p + d * u_out, step, corner.pass);
      blended = true;
      break;
    }
    if (!blended) stopHere();
  }
  path.addLine(corners.back().p, step);
  path.stop.back() = 1;
  return path;
}

/// Time-optimal speed profile along a dense path.
struct Profile {
  std::vector<double> v;  ///< speed at each point [m/s]
  std::vector<double> t;  ///< time of each point from the start [s]
  bool feasible = false;  ///< false when the start speed cannot be absorbed
};

struct ProfileLimits {
  double v_top = 0.0;  ///< speed ceiling [m/s]
  double a = 0.0;      ///< total acceleration bound [m/s^2]
  double a_n = 0.0;    ///< normal acceleration bound [m/s^2] (< a)
};

/// Step curvatures [1/m] from the turn of the heading along each step.
std::vector<double> stepCurvatures(const DensePath& path) {
  std::vector<double> kappa(path.size(), 0.0);
  for (std::size_t j = 1; j < path.size(); ++j) {
    const double turn = std::acos(std::clamp(path.from[j].dot(path.to[j]), -1.0, 1.0));
    kappa[j] = turn / path.ds[j];
  }
  return kappa;
}

/// Tangential acceleration left by the normal acceleration kappa * v^2 (friction circle).
double tangentialLeft(const ProfileLimits& limits, double kappa, double v) {
  const double a_n = kappa * v * v;
  return std::sqrt(std::max(0.0, limits.a * limits.a - a_n * a_n));
}

Profile speedProfile(const DensePath& path, const std::vector<double>& kappa,
                     const std::vector<double>& ceiling, double v0, const ProfileLimits& limits) {
  const std::size_t n = path.size();
  Profile out;
  out.v.assign(n, 0.0);
  out.t.assign(n, 0.0);
  std::vector<double>& v = out.v;
  // Point limits: v_max, the ceiling, the curvature of the adjacent steps, rests.
  for (std::size_t k = 1; k < n; ++k) {
    if (path.stop[k]) continue;  // at rest (the last point is always a stop)
    const double curvature = std::max(kappa[k], k + 1 < n ? kappa[k + 1] : 0.0);
    double limit = std::min(limits.v_top, ceiling[k]);
    if (curvature > 0) limit = std::min(limit, std::sqrt(limits.a_n / curvature));
    v[k] = limit;
  }
  v[0] = v0;
  if (n >= 2 && kappa[1] * v0 * v0 > limits.a_n) return out;  // cannot turn at the start speed
  // Forward pass (acceleration), then backward pass (braking); the normal acceleration of a step
  // is bounded with the larger of its end speeds.
  for (std::size_t k = 1; k < n; ++k) {
    const double reach = std::sqrt(v[k - 1] * v[k - 1] + 2 * limits.a * path.ds[k]);
    const double upper = std::min(v[k], reach);
    const double a_t = tangentialLeft(limits, kappa[k], std::max(v[k - 1], upper));
    v[k] = std::min(v[k], std::sqrt(v[k - 1] * v[k - 1] + 2 * a_t * path.ds[k]));
  }
  for (std::size_t k = n - 1; k-- > 0;) {
    const double reach = std::sqrt(v[k + 1] * v[k + 1] + 2 * limits.a * path.ds[k + 1]);
    const double upper = std::min(v[k], reach);
    const double a_t = tangentialLeft(limits, kappa[k + 1], std::max(v[k + 1], upper));
    const double brake = std::sqrt(v[k + 1] * v[k + 1] + 2 * a_t * path.ds[k + 1]);
    if (k == 0) {
      if (brake < v0 - 1e-12) return out;
    } else {
      v[k] = std::min(v[k], brake);
    }
  }
  const double a_rest = std::sqrt(limits.a * limits.a - limits.a_n * limits.a_n);
  for (std::size_t k = 1; k < n; ++k) {
    const double mean = 0.5 * (v[k - 1] + v[k]);
    // A step between two rests accelerates for its first half and brakes for its second half.
    out.t[k] = out.t[k - 1] + (mean > 0 ? path.ds[k] / mean : 2 * std::sqrt(path.ds[k] / a_rest));
  }
  out.feasible = std::isfinite(out.t.back());
  return out;
}

/// Entry variants tried in order for a moving start.
enum class EntryKind { kNone, kBlend, kStraightBlend, kStraightStop };

struct Entry {
  EntryKind kind = EntryKind::kNone;
  double length_m = 0.0;  ///< entry blend leg or straight prefix length
};

/// Corners for one entry variant; nullopt when a straight prefix is blocked.
std::optional<std::vector<Corner>> cornersWithEntry(const std::vector<Corner>& base, const Vec3& u0,
                                                    const Entry& entry,
                                                    const SegmentFreeFn& is_free) {
  std::vector<Corner> corners = base;
  const Vec3& p0 = base.front().p;
  if (entry.kind == EntryKind::kNone) return corners;
  Corner extra;
  extra.p = p0 + u0 * entry.length_m;
  extra.entry = entry.kind == EntryKind::kBlend;
  extra.stop = entry.kind == EntryKind::kStraightStop;
  if (entry.kind != EntryKind::kBlend) {
    if (!is_free(p0, extra.p)) return std::nullopt;
    if (base.size() >= 2 && !is_free(extra.p, base[1].p)) return std::nullopt;
  }
  corners.insert(corners.begin() + 1, extra);
  return corners;
}

/// The polyline of all legs: start, leg points (consecutive duplicates dropped), viewpoint marks
/// on the ends of all legs but the last. `yaws[i]` is leg i's yaw.
std::vector<Corner> legCorners(const Vec3& start, const std::vector<MotionLeg>& legs) {
  std::vector<Corner> corners{Corner{start}};
  for (std::size_t i = 0; i < legs.size(); ++i) {
    for (const Vec3& w : legs[i].path_W) {
      if ((w - corners.back().p).norm() > kSamePointM) corners.push_back(Corner{w});
    }
    // A zero-length leg merges into the previous one; nothing is passed at the start itself.
    if (corners.size() > 1) corners.back().pass = static_cast<int>(i);
  }
  corners.back().pass = -1;  // the end: at rest with the last leg's yaw
  return corners;
}

/// Samples of the time-parameterised path: a uniform grid plus a sample at the exact time of
/// every rest and viewpoint pass; positions are integrated from the velocities.
std::vector<TrajectorySample> sample(const DensePath& path, const Profile& profile,
                                     const MotionStart& start, double dt, double a_rest) {
  const std::size_t n = path.size();
  const std::vector<double>& v = profile.v;
  const std::vector<double>& t = profile.t;
  // Anchors: rests, viewpoint passes and the end get a sample at their exact time.
  std::vector<std::size_t> anchor_points;
  for (std::size_t k = 1; k < n; ++k) {
    if ((path.stop[k] && v[k] == 0.0) || path.pass[k] >= 0) anchor_points.push_back(k);
  }
  struct Slot {
    double t;
    std::size_t point;  // n = not anchored
  };
  std::vector<Slot> slots;
  std::size_t next = 0;
  const double duration = t.back();
  for (int i = 1;; ++i) {
    const double grid = std::min(i * dt, duration);
    while (next < anchor_points.size() && t[anchor_points[next]] <= grid + kMinSampleGapS) {
      const double ta = t[anchor_points[next]];
      if (slots.empty() || ta > slots.back().t + 1e-9) slots.push_back({ta, anchor_points[next]});
      ++next;
    }
    if (next == anchor_points.size() && (slots.empty() || slots.back().t >= duration)) break;
    if (grid > (slots.empty() ? 0.0 : slots.back().t) + kMinSampleGapS &&
        (next == anchor_points.size() || grid < t[anchor_points[next]] - kMinSampleGapS)) {
      slots.push_back({grid, n});
    }
  }

  std::vector<TrajectorySample> samples;
  samples.push_back({start.t_s, start.position_W, start.velocity_W, wrapAngle(start.yaw_rad), 0.0});
  std::size_t rest_sample = 0;  // last sample whose position is exact
  std::size_t k = 0;
  for (const Slot& slot : slots) {
    TrajectorySample s;
    s.t_s = start.t_s + slot.t;
    if (slot.point < n) {
      const std::size_t j = slot.point;
      s.velocity_W = path.stop[j] ? Vec3(Vec3::Zero()) : Vec3(path.to[j] * v[j]);
    } else {
      while (k + 2 < n && t[k + 1] <= slot.t) ++k;
      const double tau = slot.t - t[k];
      const double h = t[k + 1] - t[k];
      const double length = path.ds[k + 1];
      double along = 0.0, speed = 0.0;
      if (v[k] + v[k + 1] > 0) {
        const double acc = (v[k + 1] - v[k]) / h;
        along = v[k] * tau + 0.5 * acc * tau * tau;
        speed = v[k] + acc * tau;
      } else if (tau < 0.5 * h) {
        along = 0.5 * a_rest * tau * tau;
        speed = a_rest * tau;
      } else {
        const double left = h - tau;
        along = length - 0.5 * a_rest * left * left;
        speed = a_rest * left;
      }
      along = std::clamp(along, 0.0, length);
      const Vec3 heading =
          (path.from[k + 1] + (path.to[k + 1] - path.from[k + 1]) * (along / length)).normalized();
      s.velocity_W = heading * std::max(0.0, speed);
    }
    const TrajectorySample& prev = samples.back();
    s.position_W = prev.position_W + 0.5 * (prev.velocity_W + s.velocity_W) * (s.t_s - prev.t_s);
    samples.push_back(s);
    if (slot.point < n && path.stop[slot.point]) {
      // Spread the integration residual to the exact rest point as a constant velocity offset
      // on the samples strictly between the two rests, keeping every interval consistent
      // (p_b - p_a = h (v_a + v_b) / 2) so Trajectory::at stays piecewise quadratic.
      const std::size_t b = rest_sample, e = samples.size() - 1;
      const Vec3 residual = path.points[slot.point] - samples[e].position_W;
      const double span = samples[e].t_s - samples[b].t_s;
      const double h_first = samples[b + 1].t_s - samples[b].t_s;
      const double h_last = samples[e].t_s - samples[e - 1].t_s;
      if (e > b + 1 && span - 0.5 * (h_first + h_last) > 0) {
        const Vec3 offset = residual / (span - 0.5 * (h_first + h_last));
        Vec3 shift = Vec3::Zero();
        for (std::size_t i = b + 1; i <= e; ++i) {
          const double h = samples[i].t_s - samples[i - 1].t_s;
          const double u_prev = i - 1 > b ? 1.0 : 0.0, u = i < e ? 1.0 : 0.0;
          shift += offset * (0.5 * h * (u_prev + u));
          samples[i].position_W += shift;
          if (i < e) samples[i].velocity_W += offset;
        }
      }
      samples[e].position_W = path.points[slot.point];
      rest_sample = e;
    }
  }
  return samples;
}

/// True when every interval of Trajectory::at's Hermite interpolation stays within v_max and
/// a_max (acceleration is linear in each interval, so its ends bound it).
bool withinLimits(const std::vector<TrajectorySample>& samples, const MotionLimits& limits) {
  const double v_max = limits.max_speed_m_s, a_max = limits.max_acceleration_m_s2;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].velocity_W.norm() > v_max) return false;
    if (i == 0) continue;
    const TrajectorySample& a = samples[i - 1];
    const TrajectorySample& b = samples[i];
    const double h = b.t_s - a.t_s;
    const Vec3 dp = b.position_W - a.position_W;
    const Vec3 acc0 = (6 * dp - h * (4 * a.velocity_W + 2 * b.velocity_W)) / (h * h);
    const Vec3 acc1 = (-6 * dp + h * (2 * a.velocity_W + 4 * b.velocity_W)) / (h * h);
    if (acc0.norm() > a_max || acc1.norm() > a_max) return false;
    for (double x : {0.25, 0.5, 0.75}) {
      const Vec3 vel = (6 * x - 6 * x * x) / h * dp + (1 - 4 * x + 3 * x * x) * a.velocity_W +
                       (3 * x * x - 2 * x) * b.velocity_W;
      if (vel.norm() > v_max) return false;
    }
  }
  return true;
}

/// A yaw to have at an absolute time.
struct YawTarget {
  double t_s = 0.0;
  double yaw_rad = 0.0;
};

/// Yaw along the samples: looks along the motion, kept inside the cone from which the next
/// target yaw is reachable at `omega` by its time (so it is reached exactly when the timing
/// allows it; never faster than `omega`); ends with the last target's yaw, turning in place
/// after the end if needed.
void planYaw(std::vector<TrajectorySample>& samples, const std::vector<YawTarget>& targets,
             double omega, double dt, double look_ahead_s) {
  const double goal_yaw_rad = targets.back().yaw_rad;
  std::size_t target = 0, ahead = 0;
  double desired = samples.front().yaw_rad;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const double ti = samples[i].t_s;
    while (target + 1 < targets.size() && targets[target].t_s < ti - 1e-9) ++target;
    while (ahead + 1 < samples.size() && samples[ahead + 1].t_s <= ti + look_ahead_s) ++ahead;
    const Vec3 look = samples[ahead].position_W - samples[i].position_W;
    if (look.head<2>().norm() > 0.05) desired = std::atan2(look.y(), look.x());
    const double previous = samples[i - 1].yaw_rad;
    const double max_step = omega * (ti - samples[i - 1].t_s);
    const YawTarget& goal = targets[target];
    double yaw = stepYaw(previous, desired, max_step);
    const double radius = omega * (goal.t_s - ti);
    if (radius < kPi && std::abs(wrapAngle(yaw - goal.yaw_rad)) > radius) {
      // The yaw inside the cone closest to the previous one; when the timing cannot make it
      // (a target that could not be given enough time), turn towards it at full rate.
      const double error = wrapAngle(previous - goal.yaw_rad);
      yaw = wrapAngle(goal.yaw_rad + std::clamp(error, -radius, radius));
      if (std::abs(wrapAngle(yaw - previous)) > max_step * (1 + 1e-9))
        yaw = stepYaw(previous, goal.yaw_rad, max_step);
    }
    samples[i].yaw_rad = yaw;
  }
  // Hover and finish the turn if the path was too short for it.
  finishYawAtRest(samples, goal_yaw_rad, omega, dt);
}

void requireFinite(const Vec3& v, const char* what) {
  if (!v.allFinite()) fail("planFlyThrough: ", what, " is not finite");
}

/// One planning attempt with total acceleration bound `a`; empty when the start velocity cannot
/// be continued or the sampled trajectory leaves the limits.
Trajectory planWithAcceleration(const MotionStart& start, const std::vector<MotionLeg>& legs,
                                const TrajectoryConfig& config, const SegmentFreeFn& is_free,
                                double a) {
  const MotionLimits& limits = config.limits;
  ProfileLimits profile_limits{kSpeedHeadroom * limits.max_speed_m_s, a, config.normal_share * a};
  const double a_rest = std::sqrt(a * a - profile_limits.a_n * profile_limits.a_n);
  const double a_brake = 0.95 * a_rest;  // braking envelope of the yaw ceilings
  const double v0 = start.velocity_W.norm();
  const bool moving = v0 > kMovingSpeed;
  const std::vector<Corner> base = legCorners(start.position_W, legs);
  const double goal_yaw = legs.back().yaw_rad;

  // Entry variants: none (at rest, or already heading along the path), blends of growing size,
  // today's straight braking prefix with a blend, and with a stop.
  std::vector<Entry> entries;
  Vec3 u0 = Vec3::UnitX();
  if (!moving) {
    entries.push_back({EntryKind::kNone, 0.0});
  } else {
    u0 = start.velocity_W / v0;
    const double stopping_m = v0 * v0 / (2 * a_brake);
    if (base.size() >= 2) {
      const Vec3 first = (base[1].p - base[0].p).normalized();
      if (std::acos(std::clamp(first.dot(u0), -1.0, 1.0)) < kStraightTurnRad) {
        entries.push_back({EntryKind::kNone, 0.0});
      }
      const double radius = std::max(0.05, v0 * v0 / profile_limits.a_n);
      for (double scale : {0.5, 1.0, 1.5, 2.25, 3.4})
        entries.push_back({EntryKind::kBlend, scale * radius});
      entries.push_back({EntryKind::kStraightBlend, stopping_m + config.corner_blend_m});
    }
    entries.push_back({EntryKind::kStraightStop, stopping_m});
  }

  for (const Entry& entry : entries) {
    std::optional<std::vector<Corner>> corners = cornersWithEntry(base, u0, entry, is_free);
    if (!corners) continue;
    std::optional<DensePath> path;
    if (corners->size() >= 2) {
      path = buildDensePath(*corners, config, is_free);
      if (!path) continue;
    } else {
      path.emplace(corners->front().p);
    }
    if (moving) path->from[1] = u0;  // the first step leaves exactly along the start velocity
    const std::vector<double> kappa = stepCurvatures(*path);
    const std::size_t n = path->size();
    std::vector<double> ceiling(n, kInf);
    Profile profile = speedProfile(*path, kappa, ceiling, v0, profile_limits);
    if (n >= 2 && !profile.feasible) continue;

    // Yaw timing: slow a segment between consecutive viewpoints (a speed ceiling, braking
    // envelope from the start speed kept) when its yaw turn needs more time than the motion.
    std::vector<std::size_t> ends;
    std::vector<double> yaws;
    for (std::size_t k = 1; k < n; ++k) {
      if (path->pass[k] >= 0) {
        ends.push_back(k);
        yaws.push_back(legs[static_cast<std::size_t>(path->pass[k])].yaw_rad);
      }
    }
    if (n >= 2) {
      ends.push_back(n - 1);
      yaws.push_back(goal_yaw);
    }
    std::vector<double> arc(n, 0.0);
    for (std::size_t k = 1; k < n; ++k) arc[k] = arc[k - 1] + path->ds[k];
    const double omega = kYawHeadroom * limits.max_yaw_rate_rad_s;
    std::vector<char> yaw_enforced(ends.size(), 1);
    for (std::size_t i = 0; i < ends.size(); ++i) {
      const std::size_t b = i == 0 ? 0 : ends[i - 1], e = ends[i];
      const double previous_yaw = i == 0 ? start.yaw_rad : yaws[i - 1];
      const double need = std::abs(wrapAngle(yaws[i] - previous_yaw)) / omega;
      const auto segmentTime = [&](const Profile& p) { return p.t[e] - p.t[b]; };
      if (segmentTime(profile) >= need) continue;
      const std::size_t last = e - b > 1 ? e - 1 : e;
      const auto capped = [&](double cap) {
        std::vector<double> c = ceiling;
        for (std::size_t k = b + 1; k <= last; ++k) {
          c[k] = std::max(cap, std::sqrt(std::max(0.0, v0 * v0 - 2 * a_brake * arc[k])));
        }
        return c;
      };
      Profile slowest = speedProfile(*path, kappa, capped(kMinCeilingMS), v0, profile_limits);
      if (!slowest.feasible || segmentTime(slowest) < need) {
        yaw_enforced[i] = 0;  // cannot be slowed enough (too close to a moving start)
        continue;
      }
      double lo = kMinCeilingMS, hi = limits.max_speed_m_s;
      for (int iteration = 0; iteration < 30; ++iteration) {
        const double mid = 0.5 * (lo + hi);
        const Profile p = speedProfile(*path, kappa, capped(mid), v0, profile_limits);
        (p.feasible && segmentTime(p) >= need ? lo : hi) = mid;
      }
      ceiling = capped(lo);
      profile = speedProfile(*path, kappa, ceiling, v0, profile_limits);
    }

    std::vector<TrajectorySample> samples;
    if (n >= 2) {
      samples = sample(*path, profile, start, config.sample_period_s, a_rest);
    } else {
      samples.push_back({start.t_s, start.position_W, Vec3::Zero(), wrapAngle(start.yaw_rad), 0.0});
    }
    if (!withinLimits(samples, limits)) return Trajectory();
    // Yaw targets: each viewpoint passed (when its timing could be met) and the end; an end
    // that could not be given the time turns in place after the motion.
    std::vector<YawTarget> targets;
    for (std::size_t i = 0; i + 1 < ends.size(); ++i) {
      if (yaw_enforced[i]) targets.push_back({start.t_s + profile.t[ends[i]], yaws[i]});
    }
    double end_time = samples.back().t_s;
    if (!ends.empty() && !yaw_enforced.back()) end_time += kPi / omega;
    targets.push_back({end_time, goal_yaw});
    planYaw(samples, targets, omega, config.sample_period_s, config.look_ahead_s);
    return Trajectory(std::move(samples));
  }
  return Trajectory();
}

}  // namespace

Trajectory planFlyThrough(const MotionStart& start, const std::vector<MotionLeg>& legs,
                          const TrajectoryConfig& config, const SegmentFreeFn& is_free) {
  config.validate();
  requireFinite(start.position_W, "start position");
  requireFinite(start.velocity_W, "start velocity");
  requireFinite(start.acceleration_W, "start acceleration");
  if (!std::isfinite(start.yaw_rad) || !std::isfinite(start.t_s))
    fail("planFlyThrough: start time or start yaw is not finite");
  if (legs.empty()) fail("planFlyThrough: no legs (at least one viewpoint is required)");
  for (std::size_t i = 0; i < legs.size(); ++i) {
    if (!std::isfinite(legs[i].yaw_rad)) fail("planFlyThrough: leg ", i, " yaw is not finite");
    for (const Vec3& w : legs[i].path_W) {
      if (!w.allFinite()) fail("planFlyThrough: a point of leg ", i, " is not finite");
    }
  }
  if (!is_free) fail("planFlyThrough: no segment check (is_free is empty)");
  double a = 0.97 * config.limits.max_acceleration_m_s2;
  for (int attempt = 0; attempt < kAccelerationAttempts; ++attempt, a *= 0.9) {
    Trajectory trajectory = planWithAcceleration(start, legs, config, is_free, a);
    if (!trajectory.empty()) return trajectory;
  }
  return Trajectory();
}

Trajectory planMotion(const MotionStart& start, const std::vector<MotionLeg>& legs,
                      const TrajectoryConfig& config, const SegmentFreeFn& is_free) {
  if (config.fly_through) return planFlyThrough(start, legs, config, is_free);
  if (legs.empty()) fail("planMotion: no legs (at least one viewpoint is required)");
  return planTrajectory(start, legs.front().path_W, legs.front().yaw_rad, config, is_free);
}

}  // namespace stem::motion
