#!/usr/bin/env bash
# Run the walker node stack on one scenario and record the run to a bag.
#
#   scripts/walker_stack.sh --scenario FILE --bag DIR [--steps N] [--mode lockstep|realtime]
#                           [--lambda L] [--domain N] [--composed] [--print-commands]
#
# Starts the nodes of the stack's one table (walker_stack_params --nodes; the launch file
# launch/walker_stack.launch.py uses the same table) with `ros2 run walker_ros <exe>`, each with
# --ros-args --params-file config/walker.yaml, config/<node>.yaml and an overlay that gives every
# node the scenario file. sim_node waits until the graph is connected, walks, and exits; then
# every other node is stopped with SIGTERM (the recorder last, so it writes the final messages).
# DIR and DIR.logs/ (node logs) are created by this script before anything starts and must not
# exist (two runs given one --bag: the second stops). The run walks in a ROS domain of its own:
# the first free one of 1-100 (a lock no other run or test session holds), printed and written to
# DIR.logs/ros_domain_id (walker_push --run DIR joins it), unless --domain N names one or
# ROS_DOMAIN_ID was exported by you (not scripts/env.sh's default). Exit status: 0 walked, 3 the
# walker fell, 2 bad arguments or scenario, 7 the recorder's disk is full (walker_bag repair DIR),
# 9 messages never reached the recorder (the bag's gap records say which; also when the walker
# fell), 1 a node failed (its error is printed). Ctrl-C stops everything; no process is left
# behind. WALKER_STACK_EXTRA_PARAMS=FILE
# adds a parameters file of your own, applied last. --composed runs the control loop's nodes in one
# process (walker_container, one executor; stack_params.COMPOSED_GROUPS) and the recorder in its
# own; a crash of that process then ends the run (no per-node restart). Every node ends by itself
# when the simulator ends its run (/walker/run_end); the launcher then stops what is left.
# --print-commands prints each node's command line (and writes the overlay) without starting any.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ -d "$ROOT/.venv" ]]; then  # the PyPI set-up of `make setup`; on a full ROS 2 install,
  # shellcheck source=env.sh    # source your workspace's install/setup.bash before this script
  source "$ROOT/scripts/env.sh"
fi

usage() { sed -n '2,22p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
SCENARIO="" BAG="" STEPS="" MODE="" LAMBDA="" DOMAIN="" PRINT=0 COMPOSED=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --scenario) SCENARIO="${2:?--scenario needs a file}"; shift 2 ;;
    --bag) BAG="${2:?--bag needs a directory}"; shift 2 ;;
    --steps) STEPS="${2:?--steps needs a number}"; shift 2 ;;
    --mode) MODE="${2:?--mode needs lockstep or realtime}"; shift 2 ;;
    --lambda) LAMBDA="${2:?--lambda needs a number}"; shift 2 ;;
    --domain) DOMAIN="${2:?--domain needs a number}"; shift 2 ;;
    --print-commands) PRINT=1; shift ;;
    --composed) COMPOSED=(--composed); shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "walker_stack: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ -n "$SCENARIO" && -n "$BAG" ]] || { echo "walker_stack: --scenario and --bag are required" >&2; usage >&2; exit 2; }
[[ -z "$MODE" || "$MODE" == lockstep || "$MODE" == realtime ]] || { echo "walker_stack: --mode must be lockstep or realtime" >&2; exit 2; }
[[ -z "$DOMAIN" ]] || { [[ "$DOMAIN" =~ ^[0-9]+$ ]] && (( 10#$DOMAIN <= 232 )); } \
  || { echo "walker_stack: --domain must be a ROS domain id, 0-232" >&2; exit 2; }

command -v ros2 >/dev/null 2>&1 \
  || { echo "walker_stack: no 'ros2' command; run 'make setup' and 'source scripts/env.sh'" >&2; exit 2; }
PREFIX="$(python3 -c 'from ament_index_python.packages import get_package_prefix as p; print(p("walker_ros"))' 2>/dev/null)" \
  || { echo "walker_stack: walker_ros is not installed; run 'make setup' (or colcon build) first" >&2; exit 2; }
CONFIG="$PREFIX/share/walker_ros/config"
LOGS="${BAG%/}.logs"
if [[ $PRINT == 1 ]]; then
  mkdir -p "$LOGS"
else
  # The run's directories are claimed before anything starts: mkdir (not -p) is atomic, so of two
  # runs given one --bag exactly one gets it, and nothing recorded is ever written over.
  mkdir -p "$(dirname "$BAG")"
  mkdir "$BAG" 2>/dev/null \
    || { echo "walker_stack: bag directory $BAG already exists; choose a new --bag" >&2; exit 2; }
  mkdir "$LOGS" 2>/dev/null || {
    rmdir "$BAG"
    echo "walker_stack: logs directory $LOGS already exists; choose a new --bag" >&2; exit 2
  }
fi
OVERLAY="$LOGS/scenario_params.yaml"
STEPS_ARG=(); [[ -n "$STEPS" ]] && STEPS_ARG=(--steps "$STEPS")
MODE_ARG=(); [[ -n "$MODE" ]] && MODE_ARG=(--mode "$MODE")
LAMBDA_ARG=(); [[ -n "$LAMBDA" ]] && LAMBDA_ARG=(--lambda "$LAMBDA")
CONTROL="$(walker_stack_params --scenario "$SCENARIO" --bag "$BAG" --out "$OVERLAY" "${STEPS_ARG[@]}" "${MODE_ARG[@]}" "${LAMBDA_ARG[@]}")" \
  || { rm -f "$OVERLAY"; rmdir "$LOGS" 2>/dev/null || true
       [[ $PRINT == 1 ]] || rmdir "$BAG" 2>/dev/null || true; exit 2; }  # refused: nothing left

# The run's ROS domain (see the header). The lock is held on a descriptor every node inherits, so
# the domain stays taken while any process of the run lives.
if [[ $PRINT == 0 ]]; then
  if [[ -n "$DOMAIN" ]]; then
    export ROS_DOMAIN_ID=$((10#$DOMAIN)); DOMAIN_HOW="named by --domain"
  elif [[ -n "${ROS_DOMAIN_ID:-}" && "${ROS_DOMAIN_ID}" != "${WALKER_ROS_DEFAULT_DOMAIN:-}" ]]; then
    DOMAIN_HOW="ROS_DOMAIN_ID from your environment"
  else
    ROS_DOMAIN_ID=""
    LOCKDIR="${TMPDIR:-/tmp}"
    for k in $(seq 0 99); do
      d=$(( 1 + ($$ + k) % 100 ))
      [[ $d == 42 || $d == 92 || $d == 93 ]] && continue  # env.sh's default, the benchmarks'
      exec {DOMAIN_FD}>>"$LOCKDIR/walker_ros_test_domain_$d.lock"
      if flock -n "$DOMAIN_FD"; then
        # a participant that takes no lock (a node started by hand in that domain) is looked for
        if ! seen="$(python3 -m walker_ros.cli.run_domain --in-use "$d" 2>/dev/null)"; then
          ROS_DOMAIN_ID=$d; break
        fi
        echo "walker_stack: domain $d is not locked but in use ($seen); trying another" >&2
      fi
      exec {DOMAIN_FD}>&-
    done
    [[ -n "$ROS_DOMAIN_ID" ]] || { echo "walker_stack: no free ROS domain in 1-100 (every one is" \
      "held by a run or a test session); name one with --domain N" >&2; rm -f "$OVERLAY"
      rmdir "$LOGS" "$BAG" 2>/dev/null || true; exit 2; }
    export ROS_DOMAIN_ID; DOMAIN_HOW="a free one of its own"
  fi
  echo "$ROS_DOMAIN_ID" >"$LOGS/ros_domain_id"
  echo "walker_stack: ROS domain $ROS_DOMAIN_ID ($DOMAIN_HOW); join it with" \
    "'walker_push --run $BAG' or ROS_DOMAIN_ID=$ROS_DOMAIN_ID"
fi

set -m  # each node in its own process group: Ctrl-C reaches this script, which stops them
export WALKER_LAUNCHER_PID=$$  # every node ends itself (the recorder closing the bag) when this
# script is gone, even after a kill -9 (walker_ros/ros/process.py, watch_launcher)
declare -A PIDS=()
ORDER=()
start_node() {  # name executable params-files(comma-separated) [node ...: a container's]
  local name="$1" exe="$2" params="$3" file; shift 3
  local args=("$@" --ros-args --params-file "$CONFIG/walker.yaml")
  IFS=, read -r -a files <<<"$params"
  for file in "${files[@]}"; do args+=(--params-file "$CONFIG/$file"); done
  args+=(--params-file "$OVERLAY")
  if [[ -n "${WALKER_STACK_EXTRA_PARAMS:-}" ]]; then  # your own overrides, applied last
    args+=(--params-file "$WALKER_STACK_EXTRA_PARAMS")
  fi
  cmd=(ros2 run walker_ros "$exe" "${args[@]}")
  if [[ $PRINT == 1 ]]; then echo "$name: ${cmd[*]}"; return; fi
  if [[ "$name" == sim ]]; then
    PYTHONUNBUFFERED=1 "${cmd[@]}" > >(tee "$LOGS/$name.log") 2>&1 &
  elif [[ -n "${PIDS[$name]:-}" ]]; then  # a restart: the log of the first run is kept
    PYTHONUNBUFFERED=1 "${cmd[@]}" >>"$LOGS/$name.log" 2>&1 &
  else
    PYTHONUNBUFFERED=1 "${cmd[@]}" >"$LOGS/$name.log" 2>&1 &
  fi
  [[ -n "${PIDS[$name]:-}" ]] || ORDER+=("$name")
  PIDS[$name]=$!
  declare -g "CMD_${name}=$exe $params $*"
}

wait_gone() {  # seconds name...: wait until every named node has exited, at most this long,
  # then SIGKILL the rest. A node ends itself, printing where it hung, 5 s after SIGTERM (the
  # recorder 25.5 s), before this.
  local seconds="$1" name left; shift
  for _ in $(seq $((seconds * 10))); do
    left=0
    for name in "$@"; do kill -0 "${PIDS[$name]}" 2>/dev/null && left=1; done
    [[ $left == 0 ]] && return 0
    sleep 0.1
  done
  for name in "$@"; do
    if kill -0 "${PIDS[$name]}" 2>/dev/null; then
      echo "walker_stack: $name did not stop on SIGTERM; killing it" >&2
      kill -KILL "${PIDS[$name]}" 2>/dev/null || true
    fi
  done
}
# SIGTERM every node still running, the recorder last (it drains), then SIGKILL. SIGTERM, not
# SIGINT: a node still importing (before its handlers are installed) ends quietly on SIGTERM,
# where SIGINT would print a KeyboardInterrupt traceback; a running node treats both alike.
# The nodes are waited for together (one deadline), so a slow one does not delay the others'.
stop_all() {
  local name others=()
  for name in "${ORDER[@]}"; do
    [[ "$name" == recorder ]] && continue
    others+=("$name")
    kill -TERM "${PIDS[$name]}" 2>/dev/null || true
  done
  if [[ ${#others[@]} -gt 0 ]]; then wait_gone 10 "${others[@]}"; fi
  if [[ -n "${PIDS[recorder]:-}" ]]; then
    kill -TERM "${PIDS[recorder]}" 2>/dev/null || true
    wait_gone 30 recorder
  fi
}
INTERRUPTED=0
on_signal() {  # once: a second Ctrl-C while stopping does not start the stop again
  trap '' INT TERM; trap - EXIT
  INTERRUPTED=1; echo "walker_stack: interrupted, stopping the nodes" >&2; stop_all; exit 130
}
trap on_signal INT TERM
trap 'stop_all' EXIT

NODES="$(walker_stack_params --nodes "$CONTROL" "${COMPOSED[@]}")" || exit 2  # the one table
while read -r name exe params members; do
  # shellcheck disable=SC2086  # a container's node names, one word each
  start_node "$name" "$exe" "$params" $members
done <<<"$NODES"
if [[ $PRINT == 1 ]]; then trap - EXIT; exit 0; fi

# Wait for the simulator. A controller that dies (a crash, kill -9) is started again, at most
# WALKER_STACK_RESTARTS (3) times each; meanwhile sim_node runs its steps on the passive fallback
# and control resumes at the restarted node's first answer. A node refused at start (status 2)
# or out of disk (7), the recorder and any node past its restarts stop the run (status 1).
RESTART_LIMIT="${WALKER_STACK_RESTARTS:-3}"
[[ "$RESTART_LIMIT" =~ ^[0-9]+$ ]] \
  || { echo "walker_stack: WALKER_STACK_RESTARTS must be a whole number" >&2; exit 2; }
declare -A RESTARTS=() ENDED=()
SIM_STATUS=""
while :; do
  if ! kill -0 "${PIDS[sim]}" 2>/dev/null; then
    set +e; wait "${PIDS[sim]}"; SIM_STATUS=$?; set -e
    break
  fi
  for name in "${ORDER[@]}"; do
    [[ "$name" == sim || -n "${ENDED[$name]:-}" ]] && continue
    if ! kill -0 "${PIDS[$name]}" 2>/dev/null; then
      set +e; wait "${PIDS[$name]}"; st=$?; set -e
      # status 0 (or the recorder's 9): it ended with the run (/walker/run_end), its work done
      if [[ $st -eq 0 || ( "$name" == recorder && $st -eq 9 ) ]]; then
        ENDED[$name]=$st; continue
      fi
      n="${RESTARTS[$name]:-0}"
      if [[ "$name" != recorder && $st -ne 2 && $st -ne 7 && $n -lt $RESTART_LIMIT ]]; then
        RESTARTS[$name]=$((n + 1))
        echo "walker_stack: $name exited (status $st); restarting it ($((n + 1)) of" \
          "$RESTART_LIMIT); the sim walks on the passive fallback until it answers" >&2
        echo "walker_stack: --- restarted after status $st ---" >>"$LOGS/$name.log"
        eval "set -- \$CMD_${name}"
        start_node "$name" "$@"
        continue
      fi
      [[ $n -gt 0 ]] && echo "walker_stack: $name was restarted $n time(s) already" >&2
      echo "walker_stack: $name exited early (status $st), stopping the other nodes; its last" \
        "lines ($LOGS/$name.log):" >&2
      tail -n 5 "$LOGS/$name.log" | sed 's/^/  /' >&2
      [[ "$name" == recorder && $st -eq 7 ]] && exit 7  # the disk is full: the bag can be repaired
      exit 1
    fi
  done
  # `wait` for a background sleep, not a foreground one: bash runs a trap at once when a signal
  # interrupts `wait`, but after a foreground child that exits normally it may take the signal
  # as the child's (measured: a SIGINT to the launcher lost, the run walked on to its end)
  sleep 0.2 & wait $! || true
done

trap - EXIT
# every node ends by itself on the sim's /walker/run_end (the recorder after what is still queued):
# give them a few seconds before stopping what is left
declare -A BY_ITSELF=()  # the nodes that ended by themselves (on the run's end)
for name in "${!ENDED[@]}"; do BY_ITSELF[$name]=1; done
for _ in $(seq 100); do
  left=0
  for name in "${ORDER[@]}"; do
    [[ "$name" == sim || -n "${BY_ITSELF[$name]:-}" ]] && continue
    if kill -0 "${PIDS[$name]}" 2>/dev/null; then left=1; else BY_ITSELF[$name]=1; fi
  done
  [[ $left == 0 ]] && break
  sleep 0.1
done
stop_all
FAILED=()
for name in "${ORDER[@]}"; do
  [[ "$name" == sim ]] && continue
  if [[ -n "${ENDED[$name]:-}" ]]; then st=${ENDED[$name]}
  else set +e; wait "${PIDS[$name]}"; st=$?; set -e; fi
  if [[ "$name" == recorder && $st -eq 9 ]]; then DATA_LOST=1; continue; fi  # gaps recorded
  if [[ $st -ne 0 ]]; then FAILED+=("$name (status $st)"); fi
  [[ "$name" == recorder && $st -eq 7 ]] && DISK_FULL=1
done
cat "$LOGS/recorder.log" | grep -E "^recorder: (wrote|INCOMPLETE)" || true
if [[ ${#FAILED[@]} -gt 0 ]]; then
  echo "walker_stack: node(s) failed: ${FAILED[*]}; logs in $LOGS" >&2
  [[ -n "${DISK_FULL:-}" ]] && exit 7
  exit 1
fi
if [[ -n "${PIDS[recorder]:-}" && -z "${BY_ITSELF[recorder]:-}" \
      && ( "$SIM_STATUS" == 0 || "$SIM_STATUS" == 3 ) ]]; then
  # the sim ended its run, but the recorder did not end with it: it never received the run's end
  echo "walker_stack: the recorder never received the end of the run (/walker/run_end); the bag" \
    "may lack its last messages" >&2
  DATA_LOST=1
fi
if [[ -n "${DATA_LOST:-}" ]]; then  # before a fall: what the bag says of the walk is incomplete
  [[ "$SIM_STATUS" == 3 ]] && echo "walker_stack: the walker FELL (see the sim log)" >&2
  echo "walker_stack: the run LOST DATA: messages never reached the recorder (walker_bag info" \
    "$BAG lists the gaps); bag $BAG, logs $LOGS" >&2
  exit 9
fi
case "$SIM_STATUS" in
  0) echo "walker_stack: done; bag $BAG, logs $LOGS" ;;
  3) echo "walker_stack: the walker FELL (see the sim log); bag $BAG" >&2; exit 3 ;;
  *) echo "walker_stack: sim_node failed (status $SIM_STATUS); logs in $LOGS" >&2; exit 1 ;;
esac
