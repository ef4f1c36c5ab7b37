#!/usr/bin/env bash
# An identification run on the real rig, recorded: sensors + actuation + exciter + recorder.
#   scripts/identify_graph.sh [--params EXTRA.yaml]... [--log-dir DIR]     (Ctrl-C stops it all)
# The exciter plays its plan (steps, chirp 0.01-2 Hz, PRBS; 164 s by default) and then commands
# 0 Pa; stop the graph with Ctrl-C once /diagnostics says the plan was played to its end.
# Then: ros2 run gastro_control identify BAG --out identified_rig.yaml
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
exec "$root/scripts/launch.sh" --ready recorder --params "$root/config/identify_rig_graph.yaml" "$@" -- \
  gastro_actuation:actuation gastro_sensors:sensors gastro_bags:recorder gastro_control:exciter
