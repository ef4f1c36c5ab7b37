#!/usr/bin/env bash
# make contact-demo: admittance against the same law without it, on each sample preset.
#   scripts/contact_demo.sh [--rig-file IDENTIFIED.yaml] [--graph] [--law fh_sdre] [OUT_DIR]
# 1. The contact-force estimate needs the rig's identified model (Table 3 reads +1.3 N of
#    contact where there is none, docs/contact.md): without --rig-file the simulated rig is
#    identified the way a lab does it (scripts/identify_sim_graph.sh excitation run, then
#    `identify`), into OUT_DIR/identified_rig.yaml (reused when it is there).
# 2. Batch: the law alone and admittance_<law> fed the estimate, per preset (the table, with the
#    goals and the anchor's figures beside it; exit 1 when a goal is missed).
# 3. --graph: the same comparison in the node graph (lockstep, each node its own process, the
#    contact_force node feeding the controller), from the recorded bags.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
rig_file="" graph=0 law="fh_sdre" out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --rig-file) rig_file="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"; shift 2 ;;
    --graph) graph=1; shift ;;
    --law) law="$2"; shift 2 ;;
    -*) echo "contact_demo: unknown option $1 (--rig-file FILE, --graph, --law LAW)" >&2
        exit 2 ;;
    *) out="$1"; shift ;;
  esac
done
out="${out:-$root/log/contact-demo/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$out"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$((RANDOM % 100 + 101))}"
if [ -z "$rig_file" ]; then
  rig_file="$out/identified_rig.yaml"
  if [ ! -f "$rig_file" ]; then
    echo "== 1. identify the simulated rig (excitation run, then identify) -> $rig_file"
    printf '/**/recorder:\n  ros__parameters:\n    output: "%s"\n' "$out/excite_bag" \
      > "$out/excite.yaml"
    "$root/scripts/identify_sim_graph.sh" --params "$out/excite.yaml" --log-dir "$out/excite_log"
    ros2 run gastro_control identify "$out/excite_bag" --out "$rig_file" | tee "$out/identify.txt"
  fi
fi
echo "== 2. batch: $law alone and admittance_$law fed the estimate (rig file $rig_file)"
status=0
python "$root/src/gastro_sim/bench/admittance_contact.py" --laws "$law" --rig-file "$rig_file" \
  | tee "$out/batch.txt" || status=1
if [ "$graph" = 1 ]; then
  echo "== 3. graph: the same in the node graph (bags in $out/graph)"
  python "$root/src/gastro_sim/bench/admittance_contact.py" --graph "$out/graph" --laws "$law" \
    --rig-file "$rig_file" | tee "$out/graph.txt" || status=1
fi
echo "results in $out"
exit "$status"
