#!/usr/bin/env bash
# The same identification run on the simulated rig in lockstep: sim + exciter + recorder.
#   scripts/identify_sim_graph.sh [--params EXTRA.yaml]... [--log-dir DIR]
# Ends by itself after the sim's max_duration_s (config/identify_sim_graph.yaml).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
exec "$root/scripts/launch.sh" --ready recorder --params "$root/config/identify_sim_graph.yaml" --until sim "$@" -- \
  gastro_bags:recorder gastro_sim:sim gastro_control:exciter
