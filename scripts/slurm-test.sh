#!/usr/bin/env bash
# Runs `stem bench --shard i/n` as a real Slurm array job and checks that `stem bench merge` of the
# shards equals a one-process run of the same episodes bit for bit (scripts/bench_equal.py: every
# deterministic column of episodes.csv, the episode files without their timing keys, manifest.json,
# summary.json and summary.md).
#
# Usage: scripts/slurm-test.sh STEM_BINARY        (as root; `make slurm-test` runs it)
#
# It starts a private single-node cluster in a scratch directory: munged (its own key and socket),
# slurmctld and slurmd (its own slurm.conf, selected with SLURM_CONF, on two free ports bound to
# 127.0.0.1). A trap stops the three daemons by PID (SIGTERM: slurmd, slurmctld, munged) and removes
# the scratch directory on every exit. Nothing outside the scratch directory is used or changed.
# Environment: SLURM_TEST_SHARDS (default 3), SLURM_TEST_TIMEOUT [s] for the array (default 300).
set -euo pipefail

die() { echo "slurm-test: error: $*" >&2; exit 1; }
[ $# -eq 1 ] || die "usage: scripts/slurm-test.sh STEM_BINARY"
[ -x "$1" ] || die "$1: not an executable stem binary"
STEM="$(realpath "$1")"
REPO="$(cd "$(dirname "$0")/.." && pwd)"
SHARDS="${SLURM_TEST_SHARDS:-3}"
TIMEOUT="${SLURM_TEST_TIMEOUT:-300}"
PY=/usr/bin/python3; [ -x "$PY" ] || PY=python3
# The bench of the test: 2 methods x 2 trials of 10 simulated seconds in the small test room.
BENCH=(bench --scenes tests/data/mission/room.yaml --methods "greedy,stem" --trials 2
       --time-limit 10 --jobs 1 --no-plots --quiet)

# ---- prerequisites --------------------------------------------------------------------------
export PATH="$PATH:/usr/sbin:/sbin"
missing=()
for tool in munged mungekey munge unmunge slurmctld slurmd sbatch sinfo squeue scontrol scancel; do
  command -v "$tool" >/dev/null || missing+=("$tool")
done
[ ${#missing[@]} -eq 0 ] ||
  die "not installed: ${missing[*]} (Debian packages slurm-wlm and munge): run scripts/install-deps.sh"
[ "$(id -u)" -eq 0 ] || die "must run as root (slurmd starts the jobs; SlurmUser=root)"

# ---- scratch directory and cleanup ----------------------------------------------------------
start=$(date +%s)
SCRATCH="$(mktemp -d "${TMPDIR:-/tmp}/stem-slurm-test.XXXXXX")"
chmod 755 "$SCRATCH"  # munged wants its socket's directories executable by all
mkdir -p "$SCRATCH"/{state,spool,log,shards}
SHOW_LOGS=1  # until the array job has completed
PIDS=()    # daemons in start order: munged, slurmctld, slurmd
JOBID=""  # set while the array job may be running (the trap cancels it)

stop_pid() {  # SIGTERM, up to 10 s to exit, then SIGKILL
  local pid=$1
  kill -TERM "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
  kill -0 "$pid" 2>/dev/null && { echo "slurm-test: $pid ignored SIGTERM, killing" >&2; kill -KILL "$pid"; }
  wait "$pid" 2>/dev/null || true
}
cleanup() {
  local rc=$?
  set +e
  [ -n "$JOBID" ] && [ ${#PIDS[@]} -ge 2 ] && scancel "$JOBID" 2>/dev/null && sleep 1
  if [ $rc -ne 0 ] && [ "$SHOW_LOGS" = 1 ]; then  # the daemons' and the tasks' last words
    for f in "$SCRATCH"/log/*; do [ -s "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }; done >&2
  fi
  for ((k = ${#PIDS[@]} - 1; k >= 0; k--)); do stop_pid "${PIDS[k]}"; done  # slurmd first
  rm -rf "$SCRATCH"
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---- munged: a private key and socket ------------------------------------------------------
SOCK="$SCRATCH/munge.socket"
mungekey -c -k "$SCRATCH/munge.key"
munged -F --socket="$SOCK" --key-file="$SCRATCH/munge.key" --pid-file="$SCRATCH/munged.pid" \
  --seed-file="$SCRATCH/munged.seed" --log-file="$SCRATCH/log/munged.log" >/dev/null 2>&1 &
PIDS+=($!)
for _ in $(seq 50); do [ -S "$SOCK" ] && break; sleep 0.2; done
munge -S "$SOCK" -n | unmunge -S "$SOCK" >/dev/null || die "munged does not answer on $SOCK"

# ---- slurm.conf: one node (this host, 127.0.0.1), two free ports, everything in SCRATCH ------
read -r CTLD_PORT SLURMD_PORT < <("$PY" -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*(x.getsockname()[1] for x in s))')
NODE="$(hostname -s)"  # slurmctld only runs on the host named in SlurmctldHost
export SLURM_CONF="$SCRATCH/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=stemtest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
# Bind both daemons to 127.0.0.1 (the node's address) instead of 0.0.0.0.
CommunicationParameters=NoInAddrAny,NoCtldInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
StateSaveLocation=$SCRATCH/state
SlurmdSpoolDir=$SCRATCH/spool
SlurmctldPidFile=$SCRATCH/slurmctld.pid
SlurmdPidFile=$SCRATCH/slurmd.pid
SlurmctldLogFile=$SCRATCH/log/slurmctld.log
SlurmdLogFile=$SCRATCH/log/slurmd.log
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=1000
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF

# ---- slurmctld and slurmd in the foreground (-D), so that $! is the daemon's PID -----------
slurmctld -D -f "$SLURM_CONF" >/dev/null 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" >/dev/null 2>&1 &
PIDS+=($!)
state=""
for _ in $(seq 60); do
  state="$(sinfo -h -N -n "$NODE" -o %t 2>/dev/null || true)"
  [ "$state" = idle ] && break
  for pid in "${PIDS[@]}"; do kill -0 "$pid" 2>/dev/null || die "daemon $pid exited during start"; done
  sleep 1
done
[ "$state" = idle ] || die "node $NODE not idle after 60 s (state '${state:-no answer}')"
echo "slurm-test: node $NODE idle (slurmctld 127.0.0.1:$CTLD_PORT, slurmd 127.0.0.1:$SLURMD_PORT)" \
  "after $(($(date +%s) - start)) s"

# ---- the array job: task i runs shard i/SHARDS ---------------------------------------------
cat >"$SCRATCH/bench.sbatch" <<EOF
#!/bin/bash
set -euo pipefail
echo "array job \$SLURM_ARRAY_JOB_ID task \$SLURM_ARRAY_TASK_ID on \$SLURMD_NODENAME"
exec "$STEM" ${BENCH[*]} --shard \$SLURM_ARRAY_TASK_ID/$SHARDS --out "$SCRATCH/shards/\$SLURM_ARRAY_TASK_ID"
EOF
JOBID="$(sbatch --parsable --array=1-"$SHARDS" --cpus-per-task=1 --time=30 --chdir="$REPO" \
  --output="$SCRATCH/log/task-%a.out" "$SCRATCH/bench.sbatch")"
echo "slurm-test: submitted array job $JOBID (tasks 1-$SHARDS)"
t0=$(date +%s)
while [ -n "$(squeue -h -j "$JOBID" 2>/dev/null)" ]; do
  [ $(($(date +%s) - t0)) -lt "$TIMEOUT" ] || { squeue -j "$JOBID" >&2; die "array job not done after $TIMEOUT s"; }
  sleep 1
done
# Every task must have COMPLETED with exit code 0 (the records stay in slurmctld for MinJobAge).
states="$(scontrol -o show job "$JOBID" | grep -o -E 'ArrayTaskId=[0-9]+|JobState=[A-Z_]+|ExitCode=[0-9:]+' | paste -d' ' - - -)" ||
  die "scontrol cannot show job $JOBID"
while read -r line; do echo "slurm-test:   $line"; done <<<"$states"
[ "$(echo "$states" | grep -c 'JobState=COMPLETED ExitCode=0:0')" -eq "$SHARDS" ] ||
  die "not every array task completed with exit code 0"
JOBID=""
SHOW_LOGS=0
echo "slurm-test: array job done in $(($(date +%s) - t0)) s"

# ---- merge, the same episodes in one process, compare --------------------------------------
shard_dirs=()
for i in $(seq "$SHARDS"); do shard_dirs+=("$SCRATCH/shards/$i"); done
"$STEM" bench merge --no-plots --out "$SCRATCH/merged" "${shard_dirs[@]}"
t0=$(date +%s)
(cd "$REPO" && "$STEM" "${BENCH[@]}" --out "$SCRATCH/single")
echo "slurm-test: one-process run done in $(($(date +%s) - t0)) s"
"$PY" "$REPO/scripts/bench_equal.py" "$SCRATCH/merged" "$SCRATCH/single" ||
  die "the merged shards differ from the one-process run"
echo "slurm-test: passed: merge of $SHARDS Slurm array tasks == one process, after $(($(date +%s) - start)) s"
