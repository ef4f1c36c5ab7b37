#!/usr/bin/env bash
# The simulated rig in lockstep, recorded: sim + sequencer + controller + recorder.
#   scripts/sim_graph.sh [--processes] [--params EXTRA.yaml]... [--log-dir DIR]   (Ctrl-C stops it)
# The run ends by itself after the sim's max_duration_s (config/sim_graph.yaml).
# The four nodes run in one process (ros2 run gastro_sim graph: the same node classes and topics,
# 2.3-3.7x faster in lockstep and 282 MB instead of 625, docs/benchmarks.md); its output goes to
# DIR/graph.log. --processes: each node its own process (scripts/launch.sh, DIR/<node>.log).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
if [ "${1:-}" = "--processes" ]; then
  shift
  exec "$root/scripts/launch.sh" --ready recorder --params "$root/config/sim_graph.yaml" \
    --until sim "$@" -- \
    gastro_bags:recorder gastro_sim:sim gastro_sequencer:sequencer gastro_control:controller
fi
files=(--params-file "$root/config/sim_graph.yaml")
log_dir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --params) [ -r "${2:-}" ] || { echo "sim_graph: parameter file ${2:-} is not readable" >&2
                exit 2; }
              files+=(--params-file "$2"); shift 2 ;;
    --log-dir) log_dir="$2"; shift 2 ;;
    *) echo "sim_graph: unknown option $1 (--processes, --params FILE, --log-dir DIR)" >&2
       exit 2 ;;
  esac
done
[ -n "$log_dir" ] || log_dir="log/graph/$(date +%Y%m%d-%H%M%S)"
mkdir -p "$log_dir" || { echo "sim_graph: cannot create log directory $log_dir" >&2; exit 2; }
echo "sim_graph: sim, sequencer, controller, recorder in one process (gastro_sim graph), log" \
  "$log_dir/graph.log"
exec ros2 run gastro_sim graph --ros-args -r __ns:=/gastro "${files[@]}" \
  > "$log_dir/graph.log" 2>&1 < /dev/null
