#!/usr/bin/env bash
# The simulated rig in lockstep, recorded: sim + sequencer + controller + recorder.
#   scripts/sim_graph.sh [--params EXTRA.yaml]... [--log-dir DIR]     (Ctrl-C stops it all)
# The run ends by itself after the sim's max_duration_s (config/sim_graph.yaml).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
exec "$root/scripts/launch.sh" --ready recorder --params "$root/config/sim_graph.yaml" --until sim "$@" -- \
  gastro_bags:recorder gastro_sim:sim gastro_sequencer:sequencer gastro_control:controller
