#pragma once
// Fly-through trajectories (issue 13, candidate 1): one time-parameterised trajectory through a
// sequence of legs (each a collision-free polyline ending at a viewpoint pose) that passes every
// viewpoint but the last at speed with the viewpoint's yaw and ends at rest at the last one.
//
// Method: the corners of the polylines are smoothed by quadratic blends wherever `is_free` accepts
// them (a viewpoint's blend passes within pass_tolerance_m of it); a moving start curves into the
// path along a blend whose tangent is the start velocity. The speed profile is the time-optimal
// one on that curve (forward / backward passes) within v_max and within a_max for the vector sum
// of the tangential and normal acceleration. A leg is slowed down (a speed ceiling found by
// bisection) only when its yaw turn needs more time than the motion at omega_max. The yaw looks
// along the motion and is kept inside the cone of yaws from which the next viewpoint's yaw is
// still reachable at omega_max, so it is reached exactly when the viewpoint is passed.
//
// Limits by construction: between samples the position is a quadratic (sample positions are the
// trapezoid integral of the sample velocities, so Trajectory::at's Hermite has no cubic term) with
// constant acceleration (v_b - v_a) / h; every such acceleration is checked against a_max and
// every sample speed against v_max before the trajectory is returned (replanned with a smaller
// acceleration if not). A vehicle that measures acceleration as finite differences of position
// over any step sees a weighted mean of these interval accelerations, so it never exceeds a_max,
// including across the splice point, where the new trajectory starts from the old one's position
// and velocity at start.t_s. World frame W, SI units.

#include <vector>

#include "stem/motion/trajectory.h"

namespace stem::motion {

/// One leg: a collision-free polyline from the previous leg's end (the start for the first leg;
/// its first point may repeat it) to a viewpoint, and the yaw to have when reaching it.
struct MotionLeg {
  std::vector<Vec3> path_W;
  double yaw_rad = 0.0;
};

/// Plans through `legs` from `start` (position, velocity; acceleration checked for finiteness,
/// not needed for the limits: the trajectory's acceleration is piecewise constant anyway).
/// Returns an empty trajectory when the start velocity cannot be continued (no entry curve, no
/// straight braking prefix is free) — the caller keeps its current trajectory then. A leg of zero
/// length merges into the previous one (its yaw replaces the previous viewpoint's). With no
/// motion at all the trajectory brakes along the start velocity (if moving) and turns in place.
/// Throws stem::Error on non-finite input or an empty leg list.
Trajectory planFlyThrough(const MotionStart& start, const std::vector<MotionLeg>& legs,
                          const TrajectoryConfig& config, const SegmentFreeFn& is_free);

/// The planner's entry point: planFlyThrough when config.fly_through, otherwise exactly
/// planTrajectory(start, legs[0].path_W, legs[0].yaw_rad, config, is_free) (later legs ignored).
Trajectory planMotion(const MotionStart& start, const std::vector<MotionLeg>& legs,
                      const TrajectoryConfig& config, const SegmentFreeFn& is_free);

}  // namespace stem::motion
