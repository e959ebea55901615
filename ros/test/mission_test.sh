#!/usr/bin/env bash
# A short search mission over ROS topics: stem_sim_node (lock-step) + stem_node on a private
# roscore. Checks that the target is found and that t* equals `stem run`'s t* for the same scene,
# method and seed within one frame period (0.1 s at 10 Hz); prints both and the difference.
# Usage: mission_test.sh BUILD_DIR SOURCE_DIR [METHOD]
set -euo pipefail
BUILD="$1"
SRC="$2"
METHOD="${3:-stem}"
SCENE="$SRC/tests/data/mission/room.yaml"
LIMIT=60
source "$SRC/ros/test/ros_env.sh"

"$BUILD/apps/stem/stem" run --scene "$SCENE" --method "$METHOD" --seed 0 --stop-on-target \
  --time-limit "$LIMIT" --quiet --out "$ROS_TEST_DIR/run" >/dev/null

ros_start_master
rosparam set /use_sim_time true
ros_start stem_node "$BUILD/ros/stem_node" _scene:="$SCENE" _method:="$METHOD" _seed:=0 \
  _stop_on_target:=true
timeout 120 "$BUILD/ros/stem_sim_node" _scene:="$SCENE" _method:="$METHOD" _seed:=0 \
  _stop_on_target:=true _time_limit:="$LIMIT" _result_file:="$ROS_TEST_DIR/ros.json" \
  >"$ROS_TEST_DIR/sim.log" 2>&1 || { echo "stem_sim_node failed:"; cat "$ROS_TEST_DIR/sim.log";
  echo "stem_node log:"; cat "$ROS_TEST_DIR/stem_node.log"; exit 1; }
kill -0 "$ROS_PID_stem_node" || { echo "stem_node died:"; cat "$ROS_TEST_DIR/stem_node.log"; exit 1; }

/usr/bin/python3 - "$ROS_TEST_DIR/run/summary.json" "$ROS_TEST_DIR/ros.json" <<'PY'
import json, sys
run = json.load(open(sys.argv[1]))
ros = json.load(open(sys.argv[2]))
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
if ok:
    d = abs(t_ros - t_run)
    print(f"|t*(ROS) - t*(stem run)| = {d:.6f} s (allowed {period} s)")
    if d > period + 1e-9:
        print("FAIL: t* differs by more than one frame period"); ok = False
if ros["ack_timeouts"] != 0:
    print("FAIL: the lock-step lost frames"); ok = False
sys.exit(0 if ok else 1)
PY
