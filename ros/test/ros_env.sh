# Sourced by the ROS test scripts: a private roscore on 127.0.0.1 and a free port, in a scratch
# directory, stopped by PID when the script exits (with every node started by ros_start).
# Usage: source ros_env.sh; ros_start_master; ros_start NAME cmd...; ...; (exit stops everything)

ROS_TEST_DIR="$(mktemp -d "${TMPDIR:-/tmp}/stem-ros-test.XXXXXX")"
ROS_TEST_PIDS=()
ROSCORE_PID=""

ros_free_port() {
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

ros_stop_all() {
  local pid
  for pid in "${ROS_TEST_PIDS[@]}"; do
    kill -INT "$pid" 2>/dev/null || true
  done
  for pid in "${ROS_TEST_PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  if [ -n "$ROSCORE_PID" ]; then
    kill -INT "$ROSCORE_PID" 2>/dev/null || true
    for _ in $(seq 100); do kill -0 "$ROSCORE_PID" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$ROSCORE_PID" 2>/dev/null || true
  fi
  if [ "${ROS_TEST_KEEP:-0}" = "1" ]; then echo "ros test: logs kept in $ROS_TEST_DIR"; else rm -rf "$ROS_TEST_DIR"; fi
}

ros_start_master() {
  local port
  port="$(ros_free_port)"
  export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_HOSTNAME=127.0.0.1 ROS_IP=127.0.0.1
  export ROS_HOME="$ROS_TEST_DIR/home" ROS_LOG_DIR="$ROS_TEST_DIR/log"
  unset ROS_NAMESPACE
  trap ros_stop_all EXIT
  setsid roscore -p "$port" >"$ROS_TEST_DIR/roscore.log" 2>&1 &
  ROSCORE_PID=$!
  for _ in $(seq 200); do
    if /usr/bin/python3 -c "import xmlrpc.client, sys; xmlrpc.client.ServerProxy('$ROS_MASTER_URI').getSystemState('/probe')" 2>/dev/null; then
      echo "ros test: roscore pid $ROSCORE_PID on $ROS_MASTER_URI"
      return 0
    fi
    kill -0 "$ROSCORE_PID" 2>/dev/null || break
    sleep 0.1
  done
  echo "ros test: roscore did not come up"; cat "$ROS_TEST_DIR/roscore.log"
  return 1
}

# ros_start NAME command... : starts a node in the background, output in $ROS_TEST_DIR/NAME.log;
# its PID is in ROS_PID_<NAME>.
ros_start() {
  local name="$1"
  shift
  "$@" >"$ROS_TEST_DIR/$name.log" 2>&1 &
  ROS_TEST_PIDS+=($!)
  printf -v "ROS_PID_$name" '%s' "$!"
}

# ros_stop NAME : stops a node started by ros_start (SIGINT, then SIGKILL after 5 s) and waits
# until it has exited, so a node started next under the same ROS name does not displace it.
ros_stop() {
  local pid_var="ROS_PID_$1"
  local pid="${!pid_var}"
  kill -INT "$pid" 2>/dev/null || true
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null || true
}
