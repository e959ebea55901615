#!/usr/bin/env bash
# A short search mission over ROS topics: stem_sim_node (lock-step) + stem_node on a private
# roscore, twice. Checks that the target is found, that both runs fly the same trajectory
# (lock-step is deterministic), that the flight equals `stem run`'s for at least the first second,
# and that t* equals `stem run`'s for the same scene, method and seed within one frame period
# (0.1 s at 10 Hz; docs/ros.md "Measured: ROS mission against `stem run`").
# Usage: mission_test.sh BUILD_DIR SOURCE_DIR [METHOD]
set -euo pipefail
BUILD="$(cd "$1" && pwd)"
SRC="$(cd "$2" && pwd)"
METHOD="${3:-stem}"
SCENE="$SRC/tests/data/mission/room.yaml"
LIMIT=60
source "$SRC/ros/test/ros_env.sh"

"$BUILD/apps/stem/stem" run --scene "$SCENE" --method "$METHOD" --seed 0 --stop-on-target \
  --time-limit "$LIMIT" --quiet --out "$ROS_TEST_DIR/run" >/dev/null

ros_start_master
rosparam set /use_sim_time true
# Two lock-step runs, each with a fresh stem_node: they must fly the same episode.
for k in 1 2; do
  ros_start "stem_node$k" "$BUILD/ros/stem_node" _scene:="$SCENE" _method:="$METHOD" _seed:=0 \
    _stop_on_target:=true
  timeout 120 "$BUILD/ros/stem_sim_node" _scene:="$SCENE" _method:="$METHOD" _seed:=0 \
    _stop_on_target:=true _time_limit:="$LIMIT" _result_file:="$ROS_TEST_DIR/ros$k.json" \
    _trajectory_file:="$ROS_TEST_DIR/ros_trajectory$k.csv" >"$ROS_TEST_DIR/sim$k.log" 2>&1 || {
    echo "stem_sim_node failed:"; cat "$ROS_TEST_DIR/sim$k.log"
    echo "stem_node log:"; cat "$ROS_TEST_DIR/stem_node$k.log"; exit 1; }
  pid_var="ROS_PID_stem_node$k"
  kill -0 "${!pid_var}" || { echo "stem_node died:"; cat "$ROS_TEST_DIR/stem_node$k.log"; exit 1; }
  ros_stop "stem_node$k"
done

/usr/bin/python3 - "$ROS_TEST_DIR" <<'PY'
import csv, json, sys
d = sys.argv[1]
run = json.load(open(f"{d}/run/summary.json"))
ros = json.load(open(f"{d}/ros1.json"))
period = 0.1
t_run, t_ros = run.get("time_to_target_s"), ros.get("time_to_target_s")
print(f"mission over ROS: t* = {t_ros} s (stem run: {t_run} s), frames {ros['frames']}, "
      f"trajectories {ros['trajectories_received']}, ack timeouts {ros['ack_timeouts']}, "
      f"path {ros['path_length_m']:.3f} m, wall {ros['wall_time_s']:.1f} s")
ok = True
if not run.get("target_found") or t_run is None:
    print("FAIL: stem run did not find the target"); ok = False
if not ros.get("target_found") or t_ros is None:
    print("FAIL: the ROS mission did not find the target"); ok = False
if ros["ack_timeouts"] != 0:
    print("FAIL: the lock-step lost frames"); ok = False
for k in (1, 2):
    if "trajectory ignored" in open(f"{d}/sim{k}.log").read():
        print("FAIL: the simulator ignored a trajectory"); ok = False
a = open(f"{d}/ros_trajectory1.csv").read()
if a != open(f"{d}/ros_trajectory2.csv").read():
    print("FAIL: two lock-step runs flew different trajectories"); ok = False
else:
    print("two lock-step runs: identical trajectories (deterministic)")
# Where the flight over ROS first differs from stem run's (9 significant digits, per frame).
rows_run = list(csv.reader(open(f"{d}/run/trajectory.csv")))[1:]
rows_ros = list(csv.reader(a.splitlines()))[1:]
first = None
for x, y in zip(rows_run, rows_ros):
    if any(abs(float(p) - float(q)) > 1e-6 * max(1.0, abs(float(p))) for p, q in zip(x[1:5], y[1:5])):
        first = float(x[0]); break
print(f"flight identical to stem run's until t = {first} s (position and yaw per frame)")
if first is not None and first < 1.0:
    print("FAIL: the flight over ROS differs from stem run's within the first second"); ok = False
if ok and t_run is not None and t_ros is not None:
    dt = abs(t_ros - t_run)
    print(f"|t*(ROS) - t*(stem run)| = {dt:.3f} s (at most one frame period, {period} s)")
    if dt > period + 1e-9:
        print("FAIL: t* over ROS differs from stem run's by more than one frame period"); ok = False
sys.exit(0 if ok else 1)
PY
