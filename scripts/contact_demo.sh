#!/usr/bin/env bash
# make contact-demo: admittance against the same law without it, on each sample preset.
#   scripts/contact_demo.sh [--graph] [--estimate] [--rig-file IDENTIFIED.yaml] [--law fh_sdre]
#                           [--samples "gelatin_regular balloon"] [--duration 30] [OUT_DIR]
# 1. Batch, fed a force sensor (the simulator's true push): the law alone and admittance_<law>
#    per preset; the table with the goals and the anchor's figures beside it (exit 1 when a goal
#    is missed).
# 2. --graph: the same comparison in the node graph (lockstep, each node its own process over
#    DDS, the recorder; the rig file gives every channel a force sensor, which the sim node reads
#    as the sensors node reads its ADS1115s), figures by gastro_bags analysis from the bags; then
#    `analyze` on the first preset's two bags: its contact table per segment, the comparison
#    beside the anchor, contact.png (OUT_DIR/graph/plots).
# 3. --estimate: the same fed the contact-force estimate (no force sensor: the contact_force
#    node in the graph). The estimate needs the rig's identified model (Table 3 reads +1.3 N of
#    contact where there is none, docs/contact.md): without --rig-file the simulated rig is
#    identified the way a lab does it (scripts/identify_sim_graph.sh excitation run, then
#    `identify`), into OUT_DIR/identified_rig.yaml (reused when it is there).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
rig_file="" graph=0 estimate=0 law="fh_sdre" out="" samples="" duration=30
while [ $# -gt 0 ]; do
  case "$1" in
    --rig-file) rig_file="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"; shift 2 ;;
    --graph) graph=1; shift ;;
    --estimate) estimate=1; shift ;;
    --law) law="$2"; shift 2 ;;
    --samples) samples="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    -*) echo "contact_demo: unknown option $1 (--graph, --estimate, --rig-file FILE, --law LAW," \
             "--samples LIST, --duration S)" >&2
        exit 2 ;;
    *) out="$1"; shift ;;
  esac
done
out="${out:-$root/log/contact-demo/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$out"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$((RANDOM % 100 + 101))}"
bench=(python "$root/src/gastro_sim/bench/admittance_contact.py" --laws "$law"
       --duration "$duration")
# shellcheck disable=SC2206
[ -n "$samples" ] && bench+=(--samples $samples)
status=0
echo "== 1. batch: $law alone and admittance_$law fed a force sensor"
"${bench[@]}" --force sensor | tee "$out/batch_sensor.txt" || status=1
if [ "$graph" = 1 ]; then
  echo "== 2. graph: the same in the node graph, force sensors (bags in $out/graph)"
  "${bench[@]}" --force sensor --graph "$out/graph" | tee "$out/graph_sensor.txt" || status=1
  first="${samples%% *}"
  first="${first:-gelatin_regular}"
  echo "== 2b. analyze $first's two bags: contact per segment beside the anchor, contact.png"
  ros2 run gastro_bags analyze "$out/graph/${first}_${law}_sensor_bag" \
    "$out/graph/${first}_admittance_${law}_sensor_bag" --rig "$out/graph/rig_force_sensors.yaml" \
    --label "$law" --label "admittance_$law" --transient 10 --no-paper \
    --plots "$out/graph/plots" | tee "$out/graph_analysis.txt" || status=1
fi
if [ "$estimate" = 1 ]; then
  if [ -z "$rig_file" ]; then
    rig_file="$out/identified_rig.yaml"
    if [ ! -f "$rig_file" ]; then
      echo "== 3a. identify the simulated rig (excitation run, then identify) -> $rig_file"
      printf '/**/recorder:\n  ros__parameters:\n    output: "%s"\n' "$out/excite_bag" \
        > "$out/excite.yaml"
      "$root/scripts/identify_sim_graph.sh" --params "$out/excite.yaml" --log-dir "$out/excite_log"
      ros2 run gastro_control identify "$out/excite_bag" --out "$rig_file" | tee "$out/identify.txt"
    fi
  fi
  echo "== 3. batch: fed the contact-force estimate (rig file $rig_file)"
  "${bench[@]}" --force estimate --rig-file "$rig_file" | tee "$out/batch_estimate.txt" || status=1
  if [ "$graph" = 1 ]; then
    echo "== 3b. graph: fed the contact_force node's estimate"
    "${bench[@]}" --force estimate --rig-file "$rig_file" --graph "$out/graph" \
      | tee "$out/graph_estimate.txt" || status=1
  fi
fi
echo "results in $out"
exit "$status"
