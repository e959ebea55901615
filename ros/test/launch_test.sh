#!/usr/bin/env bash
# The launch file of the build tree (ros/launch/stem_sim.launch, found through ROS_PACKAGE_PATH and
# the copied package.xml) runs a mission on the room scene to the target and shuts down.
# Usage: launch_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD="$(cd "$1" && pwd)"
SRC="$(cd "$2" && pwd)"
source "$SRC/ros/test/ros_env.sh"
ros_start_master
export ROS_PACKAGE_PATH="$BUILD/ros"
timeout 120 roslaunch "$BUILD/ros/launch/stem_sim.launch" scene:="$SRC/tests/data/mission/room.yaml" \
  stop_on_target:=true time_limit:=60 result_file:="$ROS_TEST_DIR/launch.json" \
  >"$ROS_TEST_DIR/launch.log" 2>&1 || { echo "roslaunch failed"; cat "$ROS_TEST_DIR/launch.log"; exit 1; }
/usr/bin/python3 - "$ROS_TEST_DIR/launch.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"roslaunch mission: target found {r['target_found']}, t* {r['time_to_target_s']} s, "
      f"ack timeouts {r['ack_timeouts']}")
sys.exit(0 if r["target_found"] and r["ack_timeouts"] == 0 else 1)
PY
