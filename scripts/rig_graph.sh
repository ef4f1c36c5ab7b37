#!/usr/bin/env bash
# The real rig, recorded: sensors + actuation + sequencer + controller + recorder, wall clock.
#   scripts/rig_graph.sh [--params EXTRA.yaml]... [--log-dir DIR]     (Ctrl-C stops it all)
# Before the first run: wire and check the hardware (src/gastro_sensors/README.md,
# src/gastro_actuation/README.md). The wave starts with the graph (the sequencer's ~/stop,
# ~/start, ~/restart services hold it and restart it at phase zero). The actuation node puts
# every output in its safe state on exit; its ~/emergency_stop (std_srvs/SetBool) latches.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
exec "$root/scripts/launch.sh" --ready recorder --params "$root/config/rig_graph.yaml" "$@" -- \
  gastro_actuation:actuation gastro_sensors:sensors gastro_bags:recorder \
  gastro_sequencer:sequencer gastro_control:controller
