#!/usr/bin/env bash
# Start a gastro node graph with one parameter file, one namespace and one log directory.
#
#   scripts/launch.sh [--params FILE]... [--ns NS] [--log-dir DIR] [--until NAME] [--grace S] \
#                     [--ready NAME] [--stop-on-recorder-exit] [--] PKG:EXE[:NAME] ...
#
# Each PKG:EXE[:NAME] is started as `ros2 run PKG EXE --ros-args -r __ns:=NS -r __node:=NAME
# --params-file FILE...` (NAME defaults to EXE), with its output in DIR/NAME.log. Later --params
# files override earlier ones (ROS 2 semantics), so a run can add its overrides to the graph's file.
# Nodes start in the order given; --ready NAME waits after starting NAME until its log says
# "ready" (the recorder, once it has subscribed to the graph's topics: nothing the others
# publish is lost to its start-up), at most --ready-timeout seconds (60).
#
# The parameter files are checked whole once every node has started: a value that no node of the
# graph declares (under /** too), a section that reaches no node (a misspelt /**/ctrller, or a
# relative 'controller:', which rcl reads as /controller) stops the graph with exit 2, one line
# per problem naming the file, the line, the section and the nearest declared name.
#
# Stops: Ctrl-C or SIGTERM stops every node it started (SIGINT to each, SIGKILL after --grace
# seconds), and so does any node exiting with an error, or the --until node exiting at all (the
# simulator ends a timed run that way). Each node runs in its own process group, so a node that
# forked children is stopped whole and no orphan is left. Exit code: the --until node's code, or
# the first failing node's code, or 130/143 when interrupted.
#
# The recorder (gastro_bags:recorder) is the exception: the graph outlives it. When it ends for
# any reason (SIGKILL, a crash, a failure to write), the rig goes on and the recorder is started
# again (at once, then after 1, 2, 4 .. 60 s if it keeps ending within a minute) with
# interrupted:=<what ended it>; it raises that on /diagnostics until acknowledged and records
# into a new bag (or only reports "not recording" with restart_on_failure false). Only a refusal
# of its parameters at the first start (exit 2) stops the graph. --stop-on-recorder-exit: the
# recorder's end stops the whole graph instead, and a failure to write ends the recorder
# (restart_on_failure:=false).
set -uo pipefail

usage() { sed -n '2,32p' "$0" | sed 's/^# \{0,1\}//'; }

params=()
namespace=/gastro
log_dir=""
until_name=""
grace_s=5
ready_name=""
ready_timeout_s=60
stop_on_recorder_exit=0
while [ $# -gt 0 ]; do
  case "$1" in
    --params) params+=("$2"); shift 2 ;;
    --ns) namespace="$2"; shift 2 ;;
    --log-dir) log_dir="$2"; shift 2 ;;
    --until) until_name="$2"; shift 2 ;;
    --grace) grace_s="$2"; shift 2 ;;
    --ready) ready_name="$2"; shift 2 ;;
    --ready-timeout) ready_timeout_s="$2"; shift 2 ;;
    --stop-on-recorder-exit) stop_on_recorder_exit=1; shift ;;
    -h|--help) usage; exit 0 ;;
    --) shift; break ;;
    -*) echo "launch: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || { echo "launch: no node given" >&2; usage >&2; exit 2; }
for file in "${params[@]}"; do
  [ -r "$file" ] || { echo "launch: parameter file $file is not readable" >&2; exit 2; }
done
[ -n "$log_dir" ] || log_dir="log/graph/$(date +%Y%m%d-%H%M%S)"
mkdir -p "$log_dir" || { echo "launch: cannot create log directory $log_dir" >&2; exit 2; }
command -v ros2 >/dev/null || { echo "launch: no ros2 on PATH (source scripts/env.sh)" >&2; exit 2; }

# every node started through gastro_ros.spin writes what it declares here (graph_parameters)
declared_dir="$log_dir/declared"
rm -rf "$declared_dir"
export GASTRO_DECLARED_PARAMETERS_DIR="$declared_dir"
node_fqns=()
recorder_name=""
recorder_started_s=0

set -m   # job control: every background node gets its own process group
declare -A pid_of=()
order=()
ros_args=(--ros-args -r "__ns:=$namespace")
for file in "${params[@]}"; do ros_args+=(--params-file "$file"); done

# set before the first start: a signal while waiting for --ready stops what was started
interrupted=0
trap 'interrupted=130' INT
trap 'interrupted=143' TERM
for spec in "$@"; do
  [ "$interrupted" -eq 0 ] || break
  IFS=: read -r package executable name <<< "$spec"
  if [ -z "${package:-}" ] || [ -z "${executable:-}" ]; then
    echo "launch: node spec '$spec' is not PKG:EXE[:NAME]" >&2; exit 2
  fi
  name="${name:-$executable}"
  node_fqns+=(--node "${namespace%/}/$name")
  node_args=()
  if [ "$package:$executable" = gastro_bags:recorder ]; then
    recorder_name=$name; recorder_started_s=$(date +%s)
    [ "$stop_on_recorder_exit" -eq 0 ] || node_args=(-p restart_on_failure:=false)
  fi
  ros2 run "$package" "$executable" "${ros_args[@]}" -r "__node:=$name" "${node_args[@]}" \
    > "$log_dir/$name.log" 2>&1 < /dev/null &
  pid_of[$name]=$!
  order+=("$name")
  echo "launch: started $name ($package/$executable, pid $!, log $log_dir/$name.log)"
  if [ "$name" = "$ready_name" ]; then
    ready_deadline=$(( $(date +%s) + ready_timeout_s ))
    until grep -q ']: ready' "$log_dir/$name.log" 2>/dev/null; do
      [ "$interrupted" -eq 0 ] || break
      if ! kill -0 "${pid_of[$name]}" 2>/dev/null; then
        echo "launch: $name exited before it was ready; last lines of $log_dir/$name.log:" >&2
        tail -n 5 "$log_dir/$name.log" >&2
        break
      fi
      if [ "$(date +%s)" -ge "$ready_deadline" ]; then
        echo "launch: $name not ready within ${ready_timeout_s}s; starting the others" >&2
        break
      fi
      sleep 0.05
    done
    grep -q ']: ready' "$log_dir/$name.log" 2>/dev/null && echo "launch: $name ready"
  fi
done

if [ "$interrupted" -eq 0 ] && [ "${#params[@]}" -gt 0 ]; then
  python3 -m gastro_ros.graph_parameters --declared-dir "$declared_dir" "${node_fqns[@]}" \
    -- "${params[@]}" > "$log_dir/parameter_check.log" 2>&1 < /dev/null &
  pid_of[parameter_check]=$!
  order+=(parameter_check)
fi

# The recorder ended: start it again after a backoff (a background sleep ends `wait -n`).
recorder_restarts=0
restart_delay_s=0
restart_timer=""
restart_reason=""
schedule_recorder_restart() {
  local code=$1 signal_name=""
  [ "$code" -le 128 ] || signal_name=" (SIG$(kill -l $((code - 128)) 2>/dev/null))"
  restart_reason="exit code $code$signal_name at $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  if [ $(( $(date +%s) - recorder_started_s )) -ge 60 ]; then restart_delay_s=0; fi
  echo "launch: the graph keeps running without $recorder_name; starting it again in" \
    "${restart_delay_s}s (it reports the interruption on /diagnostics until acknowledged)" >&2
  sleep "$restart_delay_s" &
  restart_timer=$!
  restart_delay_s=$(( restart_delay_s == 0 ? 1 : (restart_delay_s >= 30 ? 60 : restart_delay_s * 2) ))
}
start_recorder_again() {
  local previous_bag
  previous_bag=$(grep -o 'recording \(again \)\{0,1\}to [^ ]*' "$log_dir/$recorder_name.log" \
    2>/dev/null | tail -n 1 | sed 's/.* to //')
  ros2 run gastro_bags recorder "${ros_args[@]}" -r "__node:=$recorder_name" \
    -p "interrupted:='$restart_reason'" -p "previous_bag:='$previous_bag'" \
    >> "$log_dir/$recorder_name.log" 2>&1 < /dev/null &
  pid_of[$recorder_name]=$!
  recorder_started_s=$(date +%s)
  recorder_restarts=$(( recorder_restarts + 1 ))
  echo "launch: started $recorder_name again (pid $!, after $restart_reason; previous bag" \
    "${previous_bag:-unknown})"
}

exit_code=0
while [ "$interrupted" -eq 0 ]; do
  wait -n 2>/dev/null
  [ "$interrupted" -eq 0 ] || break
  stop=0
  if [ -n "$restart_timer" ] && ! kill -0 "$restart_timer" 2>/dev/null; then
    wait "$restart_timer" 2>/dev/null; restart_timer=""
    start_recorder_again
  fi
  for name in "${order[@]}"; do
    pid="${pid_of[$name]:-}"
    [ -n "$pid" ] || continue
    if ! kill -0 "$pid" 2>/dev/null; then
      wait "$pid"; code=$?
      unset "pid_of[$name]"
      echo "launch: $name exited with code $code"
      if [ "$name" = "$until_name" ]; then exit_code=$code; stop=1
      elif [ "$name" = "$recorder_name" ] && [ "$stop_on_recorder_exit" -eq 0 ] &&
           { [ "$code" -ne 2 ] || [ "$recorder_restarts" -gt 0 ]; }; then
        if [ "$code" -eq 2 ]; then
          echo "launch: $name refused to start again (code 2); the graph runs unrecorded;" \
            "last lines of $log_dir/$name.log:" >&2
          tail -n 5 "$log_dir/$name.log" >&2
        else
          schedule_recorder_restart "$code"
        fi
      elif [ "$name" = "$recorder_name" ] && [ "$stop_on_recorder_exit" -eq 1 ]; then
        exit_code=$code; stop=1
        echo "launch: $name ended; stopping the graph (--stop-on-recorder-exit)" >&2
      elif [ "$name" = parameter_check ]; then
        if [ "$code" -eq 0 ]; then cat "$log_dir/$name.log"
        else cat "$log_dir/$name.log" >&2; exit_code=$code; stop=1; fi
      elif [ "$code" -ne 0 ]; then exit_code=$code; stop=1
        echo "launch: $name failed; last lines of $log_dir/$name.log:" >&2
        tail -n 5 "$log_dir/$name.log" >&2
      fi
    fi
  done
  [ "$stop" -eq 0 ] || break
  [ "${#pid_of[@]}" -gt 0 ] || [ -n "$restart_timer" ] || break
done
trap '' INT TERM   # the shutdown below must not be interrupted half way
[ -z "$restart_timer" ] || kill -- "-$restart_timer" 2>/dev/null

alive() { for name in "${!pid_of[@]}"; do kill -0 "${pid_of[$name]}" 2>/dev/null && return 0; done; return 1; }
for name in "${!pid_of[@]}"; do kill -INT -- "-${pid_of[$name]}" 2>/dev/null; done
deadline=$(( $(date +%s) + grace_s ))
while alive && [ "$(date +%s)" -lt "$deadline" ]; do sleep 0.1; done
for name in "${!pid_of[@]}"; do
  if kill -0 "${pid_of[$name]}" 2>/dev/null; then
    echo "launch: $name did not stop within ${grace_s}s; killing it" >&2
    kill -KILL -- "-${pid_of[$name]}" 2>/dev/null
  fi
  wait "${pid_of[$name]}" 2>/dev/null
done
[ "$interrupted" -eq 0 ] || exit_code=$interrupted
echo "launch: graph stopped (logs in $log_dir)"
exit "$exit_code"
