#!/usr/bin/env bash
# Bad input on the topics of a running stem_node (private roscore): bad_input_client publishes
# wrong encodings, mismatched sizes, frames before camera info, stale and NaN odometry between
# good frames and checks the status answers. Here: stem_node is still running afterwards and
# logged each kind of problem exactly once (a repeated bad encoding is not logged again).
# Usage: bad_input_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD="$(cd "$1" && pwd)"
SRC="$(cd "$2" && pwd)"
source "$SRC/ros/test/ros_env.sh"
ros_start_master
ros_start stem_node "$BUILD/ros/stem_node" _scene:="$SRC/tests/data/mission/room.yaml" _method:=stem
"$BUILD/ros/test/bad_input_client" || { echo "stem_node log:"; cat "$ROS_TEST_DIR/stem_node.log"; exit 1; }
kill -0 "$ROS_PID_stem_node" || { echo "FAIL: stem_node died"; cat "$ROS_TEST_DIR/stem_node.log"; exit 1; }
log="$ROS_TEST_DIR/stem_node.log"
fail=0
for reason in "no valid camera info" "depth: encoding" "labels: encoding" "depth image is 100 x 50" \
              "label image is 100 x 50" "stale odometry" "odometry: non-finite position"; do
  n=$(grep -c -- "$reason" "$log" || true)
  echo "logged $n x: $reason"
  [ "$n" = "1" ] || fail=1
done
[ "$fail" = "0" ] || { echo "FAIL: each problem must be logged exactly once"; cat "$log"; exit 1; }
echo "bad input: every frame answered, each problem logged once, stem_node still running"
