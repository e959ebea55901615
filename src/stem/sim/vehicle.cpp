#include "stem/sim/vehicle.h"

#include <algorithm>
#include <cmath>

#include "stem/core/error.h"

namespace stem::sim {

Trajectory::Trajectory(std::vector<TrajectorySample> samples) : samples_(std::move(samples)) {
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const auto& s = samples_[i];
    if (!std::isfinite(s.t_s) || !s.position_W.allFinite() || !s.velocity_W.allFinite() ||
        !std::isfinite(s.yaw_rad) || !std::isfinite(s.yaw_rate_rad_s)) {
      fail("Trajectory: sample ", i, " is not finite");
    }
    if (i > 0 && !(s.t_s > samples_[i - 1].t_s)) {
      fail("Trajectory: sample ", i, " time ", s.t_s, " s is not after the previous sample's ",
           samples_[i - 1].t_s, " s");
    }
  }
  if (!samples_.empty()) {
    t_begin_ = samples_.front().t_s;
    t_end_ = samples_.back().t_s;
  }
}

Trajectory::Trajectory(std::function<TrajectorySample(double)> sample_at, double t_begin_s,
                       double t_end_s)
    : sample_at_(std::move(sample_at)), t_begin_(t_begin_s), t_end_(t_end_s) {
  if (!sample_at_) fail("Trajectory: empty callback");
  if (!std::isfinite(t_begin_s) || !std::isfinite(t_end_s) || t_end_s < t_begin_s) {
    fail("Trajectory: callback interval [", t_begin_s, ", ", t_end_s,
         "] s must be finite and ordered");
  }
}

TrajectorySample Trajectory::at(double t_s) const {
  TrajectorySample out;
  if (sample_at_) {
    out = sample_at_(std::clamp(t_s, t_begin_, t_end_));
    if (!out.position_W.allFinite() || !std::isfinite(out.yaw_rad)) {
      fail("Trajectory: callback returned a non-finite pose at t = ", t_s, " s");
    }
  } else {
    STEM_ASSERT(!samples_.empty(), "sampling an empty trajectory");
    if (t_s <= t_begin_) {
      out = samples_.front();
    } else if (t_s >= t_end_) {
      out = samples_.back();
    } else {
      const auto it =
          std::upper_bound(samples_.begin(), samples_.end(), t_s,
                           [](double t, const TrajectorySample& s) { return t < s.t_s; });
      const TrajectorySample& b = *it;
      const TrajectorySample& a = *(it - 1);
      const double w = (t_s - a.t_s) / (b.t_s - a.t_s);
      out.position_W = a.position_W + w * (b.position_W - a.position_W);
      out.velocity_W = a.velocity_W + w * (b.velocity_W - a.velocity_W);
      out.yaw_rad = wrapAngle(a.yaw_rad + w * wrapAngle(b.yaw_rad - a.yaw_rad));
      out.yaw_rate_rad_s = a.yaw_rate_rad_s + w * (b.yaw_rate_rad_s - a.yaw_rate_rad_s);
    }
  }
  out.t_s = t_s;
  if (t_s >= t_end_) {
    out.velocity_W.setZero();
    out.yaw_rate_rad_s = 0.0;
  }
  return out;
}

Trajectory Trajectory::throughWaypoints(const std::vector<Pose>& waypoints, double t0_s,
                                        double v_max, double a_max, double omega_max,
                                        double sample_dt_s) {
  if (!(v_max > 0) || !(a_max > 0) || !(omega_max > 0) || !(sample_dt_s > 0)) {
    fail("Trajectory::throughWaypoints: v_max, a_max, omega_max and sample_dt_s must be > 0");
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (!waypoints[i].isFinite())
      fail("Trajectory::throughWaypoints: waypoint ", i, " is not finite");
  }
  std::vector<TrajectorySample> samples;
  if (waypoints.empty()) return Trajectory();
  double t = t0_s;
  samples.push_back({t, waypoints[0].position_W, Vec3::Zero(), waypoints[0].yaw_rad, 0.0});
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    const Vec3 p0 = waypoints[i - 1].position_W, d = waypoints[i].position_W - p0;
    const double length = d.norm();
    const double yaw0 = waypoints[i - 1].yaw_rad;
    const double dyaw = wrapAngle(waypoints[i].yaw_rad - yaw0);
    // Fastest trapezoid (or triangle) for the distance, stretched to the yaw turn if that is
    // slower.
    const double t_acc = v_max / a_max;
    const double t_pos =
        length >= v_max * t_acc ? length / v_max + t_acc : 2.0 * std::sqrt(length / a_max);
    const double duration = std::max({t_pos, std::abs(dyaw) / omega_max, 1e-9});
    // Cruise speed that covers `length` in `duration` with acceleration a_max (smaller root).
    const double disc = std::max(0.0, duration * duration - 4.0 * length / a_max);
    const double v_c = 0.5 * a_max * (duration - std::sqrt(disc));
    const double t_ramp = v_c / a_max;
    auto distance = [&](double tau) {  // along the segment at time tau in [0, duration]
      if (tau < t_ramp) return 0.5 * a_max * tau * tau;
      if (tau > duration - t_ramp) {
        const double r = duration - tau;
        return length - 0.5 * a_max * r * r;
      }
      return 0.5 * a_max * t_ramp * t_ramp + v_c * (tau - t_ramp);
    };
    auto speed = [&](double tau) {
      if (tau < t_ramp) return a_max * tau;
      if (tau > duration - t_ramp) return a_max * (duration - tau);
      return v_c;
    };
    const Vec3 dir = length > 0 ? Vec3(d / length) : Vec3::Zero();
    const double yaw_rate = dyaw / duration;
    const int n = std::max(1, static_cast<int>(std::ceil(duration / sample_dt_s)));
    for (int k = 1; k <= n; ++k) {
      const double tau = duration * k / n;
      samples.push_back({t + tau, p0 + dir * std::min(length, distance(tau)), dir * speed(tau),
                         wrapAngle(yaw0 + yaw_rate * tau), k == n ? 0.0 : yaw_rate});
    }
    t += duration;
  }
  return Trajectory(std::move(samples));
}

// ---------------------------------------------------------------------------------------------

void VehicleConfig::validate() const {
  limits.validate("VehicleConfig.limits");
  checkField(limit_tolerance >= 0 && limit_tolerance < 1, "VehicleConfig", "limit_tolerance",
             limit_tolerance, "must be in [0, 1)");
  checkField(std::isfinite(lag_time_constant_s) && lag_time_constant_s >= 0, "VehicleConfig",
             "lag_time_constant_s", lag_time_constant_s, "must be finite and >= 0 s");
  checkField(std::isfinite(radius_m) && radius_m >= 0, "VehicleConfig", "radius_m", radius_m,
             "must be finite and >= 0 m");
}

const char* toString(LimitKind kind) {
  switch (kind) {
    case LimitKind::kVelocity:
      return "velocity";
    case LimitKind::kAcceleration:
      return "acceleration";
    case LimitKind::kYawRate:
      return "yaw_rate";
  }
  return "?";
}

Vehicle::Vehicle(const VehicleConfig& config, const Pose& start, double t0_s)
    : config_(config), hover_(start) {
  config_.validate();
  if (!start.isFinite() || !std::isfinite(t0_s))
    fail("Vehicle: start pose ", start.toString(), " is not finite");
  state_.t_s = t0_s;
  state_.position_W = start.position_W;
  state_.yaw_rad = start.yaw_rad;
}

void Vehicle::setTrajectory(Trajectory trajectory) {
  trajectory_ = std::move(trajectory);
  hover_ = state_.pose();
}

void Vehicle::check(LimitKind kind, double value, double limit) {
  const int k = static_cast<int>(kind);
  if (!(value > limit * (1.0 + config_.limit_tolerance))) {
    active_[k] = false;
    return;
  }
  if (!active_[k]) {
    violations_.push_back({kind, state_.t_s, state_.t_s, value, limit, state_.position_W});
    active_[k] = true;
    return;
  }
  for (auto it = violations_.rbegin(); it != violations_.rend(); ++it) {
    if (it->kind != kind) continue;
    it->t_end_s = state_.t_s;
    it->peak = std::max(it->peak, value);
    break;
  }
}

void Vehicle::step(double dt_s) {
  if (!(dt_s > 0) || !std::isfinite(dt_s))
    fail("Vehicle::step: dt = ", dt_s, " s must be finite and > 0");
  const double t = state_.t_s + dt_s;
  Pose reference = hover_;
  if (!trajectory_.empty()) {
    const TrajectorySample s = trajectory_.at(t);
    reference = Pose{s.position_W, s.yaw_rad};
  }
  Vec3 position = reference.position_W;
  double yaw = reference.yaw_rad;
  if (config_.lag_time_constant_s > 0) {
    const double w = 1.0 - std::exp(-dt_s / config_.lag_time_constant_s);
    position = state_.position_W + w * (reference.position_W - state_.position_W);
    yaw = wrapAngle(state_.yaw_rad + w * wrapAngle(reference.yaw_rad - state_.yaw_rad));
  }
  const Vec3 velocity = (position - state_.position_W) / dt_s;
  const Vec3 acceleration = (velocity - state_.velocity_W) / dt_s;  // starts from hover (v = 0)
  const double yaw_rate = wrapAngle(yaw - state_.yaw_rad) / dt_s;
  path_length_m_ += (position - state_.position_W).norm();
  state_.t_s = t;
  state_.position_W = position;
  state_.velocity_W = velocity;
  state_.acceleration_W = acceleration;
  state_.yaw_rad = yaw;
  state_.yaw_rate_rad_s = yaw_rate;
  ++steps_;
  check(LimitKind::kVelocity, velocity.norm(), config_.limits.max_speed_m_s);
  check(LimitKind::kAcceleration, acceleration.norm(), config_.limits.max_acceleration_m_s2);
  check(LimitKind::kYawRate, std::abs(yaw_rate), config_.limits.max_yaw_rate_rad_s);
}

}  // namespace stem::sim
