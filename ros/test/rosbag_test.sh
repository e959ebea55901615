#!/usr/bin/env bash
# rosbag record / replay: a lock-step mission is recorded (sensor topics, /clock and stem_node's
# trajectories); a fresh stem_node is then fed the recorded sensor topics (replay_lockstep.py) and must
# publish the same sequence of trajectories (every point equal) as in the recorded run.
# Usage: rosbag_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD="$(cd "$1" && pwd)"
SRC="$(cd "$2" && pwd)"
SCENE="$SRC/tests/data/mission/room.yaml"
source "$SRC/ros/test/ros_env.sh"
ros_start_master
rosparam set /use_sim_time true
D="$ROS_TEST_DIR"
# Waits until a rosbag recorder is registered as a subscriber of /trajectory, then lets it connect:
# stem_node's trajectories published before that would be missing from the bag (a fixed sleep was
# not enough on a loaded machine).
wait_recorder() {
  /usr/bin/python3 - <<'PY'
import os, sys, time, xmlrpc.client
master = xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"])
deadline = time.time() + 60
while time.time() < deadline:
    _, _, (_, subscribers, _) = master.getSystemState("/rosbag_test")
    nodes = dict((topic, names) for topic, names in subscribers).get("/trajectory", [])
    if any(n.startswith("/record") for n in nodes):
        sys.exit(0)
    time.sleep(0.1)
print("FAIL: rosbag record did not subscribe to /trajectory"); sys.exit(1)
PY
  sleep 1
}

ros_start node_a "$BUILD/ros/stem_node" _scene:="$SCENE" _seed:=0 _stop_on_target:=true
ros_start rec_a rosbag record -O "$D/run.bag" /depth /labels /camera_info /odometry /clock /trajectory
wait_recorder  # the recorder subscribes before the first message
timeout 120 "$BUILD/ros/stem_sim_node" _scene:="$SCENE" _seed:=0 _stop_on_target:=true \
  _time_limit:=60 >"$D/sim.log" 2>&1 || { echo "stem_sim_node failed"; cat "$D/sim.log"; exit 1; }
grep -q '"ack_timeouts": 0' "$D/sim.log" || { echo "FAIL: lock-step timeout while recording"; cat "$D/sim.log"; exit 1; }
sleep 1
kill -INT "$ROS_PID_rec_a" "$ROS_PID_node_a"
for _ in $(seq 100); do [ -f "$D/run.bag" ] && ! kill -0 "$ROS_PID_rec_a" 2>/dev/null && break; sleep 0.1; done

ros_start node_b "$BUILD/ros/stem_node" _scene:="$SCENE" _seed:=0 _stop_on_target:=true
ros_start rec_b rosbag record -O "$D/replay.bag" /trajectory
wait_recorder
# Frame by frame through the rosbag API, each frame after stem_node answered the previous one
# (`rosbag play` paces by wall time, and a loaded machine would drop frames).
/usr/bin/python3 "$SRC/ros/test/replay_lockstep.py" "$D/run.bag" >"$D/play.log" 2>&1 ||
  { echo "replay failed"; cat "$D/play.log"; exit 1; }
cat "$D/play.log"
sleep 2
kill -INT "$ROS_PID_rec_b"
for _ in $(seq 100); do [ -f "$D/replay.bag" ] && ! kill -0 "$ROS_PID_rec_b" 2>/dev/null && break; sleep 0.1; done

/usr/bin/python3 - "$D/run.bag" "$D/replay.bag" <<'PY'
import sys
import rosbag
def trajectories(path):
    out = []
    for _, m, _ in rosbag.Bag(path).read_messages(topics=["/trajectory"]):
        out.append([(m.header.stamp.to_nsec() + p.time_from_start.to_nsec(),
                     p.transforms[0].translation.x, p.transforms[0].translation.y,
                     p.transforms[0].translation.z, p.transforms[0].rotation.z,
                     p.transforms[0].rotation.w) for p in m.points])
    return out
a, b = trajectories(sys.argv[1]), trajectories(sys.argv[2])
print(f"recorded run: {len(a)} trajectories; replay: {len(b)} trajectories")
if not a:
    print("FAIL: no trajectory recorded"); sys.exit(1)
if a != b:
    n = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
    print(f"FAIL: the replay differs from trajectory {n} on"); sys.exit(1)
print("replay: the same trajectories, point for point")
PY
