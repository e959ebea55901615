#!/usr/bin/env bash
# Bad input on the topics of a running stem_node (private roscore): bad_input_client publishes
# wrong encodings, mismatched sizes, frames before camera info, stale and NaN odometry between
# good frames and checks the status answers. Here: stem_node is still running afterwards and
# logged each kind of problem exactly once (a repeated bad encoding is not logged again).
# With MODE tf_priority, stem_node takes its poses from TF and priority images instead of labels,
# and the client sends bad transforms, stale TF, stamps TF cannot look up and bad priority images.
# Usage: bad_input_test.sh BUILD_DIR SOURCE_DIR [MODE]
set -euo pipefail
BUILD="$(cd "$1" && pwd)"
SRC="$(cd "$2" && pwd)"
source "$SRC/ros/test/ros_env.sh"
MODE="${3:-odometry_labels}"
ros_start_master
if [ "$MODE" = "tf_priority" ]; then
  ros_start stem_node "$BUILD/ros/stem_node" _scene:="$SRC/tests/data/mission/room.yaml" \
    _method:=stem _pose_source:=tf _semantic_input:=priority
  filter="StemNodeBadInputTfPriority.*"
  # (a priority image with another encoding is the same kind, bad-priority: not logged again)
  reasons=("priority: 1 pixel(s) outside" "tf world -> base_link: non-finite position"
           "stale TF" "TF world <- base_link at 1 s")
else
  ros_start stem_node "$BUILD/ros/stem_node" _scene:="$SRC/tests/data/mission/room.yaml" _method:=stem
  filter="StemNodeBadInput.*"
  reasons=("no valid camera info" "depth: encoding" "labels: encoding" "depth image is 100 x 50"
           "label image is 100 x 50" "stale odometry" "odometry: non-finite position")
fi
"$BUILD/ros/test/bad_input_client" --gtest_filter="$filter" ||
  { echo "stem_node log:"; cat "$ROS_TEST_DIR/stem_node.log"; exit 1; }
kill -0 "$ROS_PID_stem_node" || { echo "FAIL: stem_node died"; cat "$ROS_TEST_DIR/stem_node.log"; exit 1; }
log="$ROS_TEST_DIR/stem_node.log"
fail=0
for reason in "${reasons[@]}"; do
  n=$(grep -c -F -- "$reason" "$log" || true)
  echo "logged $n x: $reason"
  [ "$n" = "1" ] || fail=1
done
[ "$fail" = "0" ] || { echo "FAIL: each problem must be logged exactly once"; cat "$log"; exit 1; }
echo "bad input: every frame answered, each problem logged once, stem_node still running"
