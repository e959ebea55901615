#pragma once
// Continuing the commanded trajectory (fuel_spec.md 2.4: a new plan starts from the current one a
// short horizon ahead): where the next plan starts, and the trajectory to command once it is
// planned, without a jump in position or velocity. Pure functions; the caller (the planner) owns
// the commanded trajectory. World frame W, SI units, absolute episode times.

#include <optional>

#include "stem/motion/trajectory.h"

namespace stem::motion {

/// The part of the current trajectory kept before the new plan begins: from this long before
/// "now" (= the plan's start time minus the start horizon), so the vehicle's reference still
/// covers the present when its clock is up to one sample behind [s].
inline constexpr double kKeepBeforeNowS = 0.1;

/// Start of the next plan at time t_s: the state of `current` at t_s + horizon_s (position,
/// velocity, yaw and acceleration), or `vehicle` (the measured state at t_s) when `current` is
/// empty.
MotionStart continuationStart(const Trajectory& current, double t_s, double horizon_s,
                              const MotionStart& vehicle);

/// True when `next` is not empty and begins with start's velocity (within 1e-6 m/s): it can take
/// over from the trajectory `start` was taken from. False when, for example, its braking prefix
/// was blocked.
bool continuesFrom(const Trajectory& next, const MotionStart& start);

/// The trajectory to command from start.t_s on: the samples of `current` from
/// start.t_s - horizon_s - kKeepBeforeNowS up to start.t_s, then `next` (which should begin at
/// start.t_s). `current` may be empty. Does not check continuity; see continueWith.
Trajectory splice(const Trajectory& current, const Trajectory& next, double start_t_s,
                  double horizon_s);

/// The single entry point after planning: `next`, planned from `start`, spliced onto `current`
/// (splice), or std::nullopt when `next` does not continue start's velocity; the caller then keeps
/// following `current` and decides again later.
std::optional<Trajectory> continueWith(const Trajectory& current, const Trajectory& next,
                                       const MotionStart& start, double horizon_s);

/// Holding position from `start`: a 1 s hover at start's position and yaw when the vehicle is at
/// rest (or nothing is commanded yet); when it moves, a braking trajectory along its velocity
/// (planTrajectory without waypoints), or std::nullopt when that is blocked (keep `current`).
std::optional<Trajectory> hold(const Trajectory& current, const MotionStart& start,
                               double horizon_s, const TrajectoryConfig& config,
                               const SegmentFreeFn& is_free);

}  // namespace stem::motion
