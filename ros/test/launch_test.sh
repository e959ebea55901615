#!/usr/bin/env bash
# The launch file of the build tree (ros/launch/stem_sim.launch, found through ROS_PACKAGE_PATH and
# the copied package.xml) runs a mission on the room scene to the target and shuts down, with the
# pose over odometry and over TF (pose_source:=tf).
# Usage: launch_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD="$(cd "$1" && pwd)"
SRC="$(cd "$2" && pwd)"
source "$SRC/ros/test/ros_env.sh"
ros_start_master
export ROS_PACKAGE_PATH="$BUILD/ros"
# Once with odometry, once with the pose on TF (launch argument pose_source).
for source in odometry tf; do
  timeout 120 roslaunch "$BUILD/ros/launch/stem_sim.launch" scene:="$SRC/tests/data/mission/room.yaml" \
    stop_on_target:=true time_limit:=60 pose_source:="$source" \
    result_file:="$ROS_TEST_DIR/launch_$source.json" >"$ROS_TEST_DIR/launch_$source.log" 2>&1 ||
    { echo "roslaunch ($source) failed"; cat "$ROS_TEST_DIR/launch_$source.log"; exit 1; }
  /usr/bin/python3 - "$ROS_TEST_DIR/launch_$source.json" "$source" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"roslaunch mission ({sys.argv[2]}): target found {r['target_found']}, "
      f"t* {r['time_to_target_s']} s, ack timeouts {r['ack_timeouts']}")
sys.exit(0 if r["target_found"] and r["ack_timeouts"] == 0 else 1)
PY
done
