#!/usr/bin/env bash
# A lock-step search mission over TF instead of odometry: stem_sim_node publishes the body pose
# only on /tf (~publish_tf true, ~publish_odometry false) and stem_node looks it up at each image
# stamp (~pose_source tf). Checks: the target is found, no lock-step timeout, no dropped frame, no
# ignored trajectory; prints t* against the odometry mission's (the velocity differs: TF gives
# the finite difference of the last two poses, odometry the simulator's velocity).
# Usage: tf_mission_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD="$(cd "$1" && pwd)"
SRC="$(cd "$2" && pwd)"
SCENE="$SRC/tests/data/mission/room.yaml"
LIMIT=60
source "$SRC/ros/test/ros_env.sh"

ros_start_master
rosparam set /use_sim_time true
run() {  # run NAME NODE_ARGS -- SIM_ARGS
  local name="$1"; shift
  local node_args=() sim_args=()
  while [ "$1" != "--" ]; do node_args+=("$1"); shift; done
  shift
  sim_args=("$@")
  ros_start "stem_node_$name" "$BUILD/ros/stem_node" _scene:="$SCENE" _method:=stem _seed:=0 \
    _stop_on_target:=true "${node_args[@]}"
  timeout 120 "$BUILD/ros/stem_sim_node" _scene:="$SCENE" _method:=stem _seed:=0 \
    _stop_on_target:=true _time_limit:="$LIMIT" _result_file:="$ROS_TEST_DIR/$name.json" \
    "${sim_args[@]}" >"$ROS_TEST_DIR/sim_$name.log" 2>&1 || {
    echo "stem_sim_node ($name) failed:"; cat "$ROS_TEST_DIR/sim_$name.log"
    echo "stem_node log:"; cat "$ROS_TEST_DIR/stem_node_$name.log"; exit 1; }
  local pid_var="ROS_PID_stem_node_$name"
  kill -0 "${!pid_var}" || { echo "stem_node died:"; cat "$ROS_TEST_DIR/stem_node_$name.log"; exit 1; }
  ros_stop "stem_node_$name"
}
run tf _pose_source:=tf -- _publish_tf:=true _publish_odometry:=false
run odometry --

/usr/bin/python3 - "$ROS_TEST_DIR" <<'PY'
import json, sys
d = sys.argv[1]
tf = json.load(open(f"{d}/tf.json"))
od = json.load(open(f"{d}/odometry.json"))
print(f"mission over TF: t* = {tf['time_to_target_s']} s (over odometry: {od['time_to_target_s']} s), "
      f"frames {tf['frames']}, trajectories {tf['trajectories_received']}, "
      f"ack timeouts {tf['ack_timeouts']}, path {tf['path_length_m']:.3f} m")
node_log = open(f"{d}/stem_node_tf.log").read()
ok = True
if not tf.get("target_found"):
    print("FAIL: the mission over TF did not find the target"); ok = False
if tf["ack_timeouts"] != 0:
    print("FAIL: the lock-step lost frames"); ok = False
if "dropped" in node_log or "WARN" in node_log:
    print("FAIL: stem_node warned or dropped frames over TF:"); print(node_log); ok = False
if "pose from TF world <- base_link" not in node_log:
    print("FAIL: stem_node did not take its poses from TF"); ok = False
if "trajectory ignored" in open(f"{d}/sim_tf.log").read():
    print("FAIL: the simulator ignored a trajectory"); ok = False
sys.exit(0 if ok else 1)
PY
