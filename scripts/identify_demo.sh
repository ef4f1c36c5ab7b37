#!/usr/bin/env bash
# make identify-demo: excitation run on the simulated rig -> identify -> tune -> graph runs with
# the paper's and the tuned FH-SDRE gains on the same simulated plant, compared.
#   scripts/identify_demo.sh [OUT_DIR]      (default log/identify-demo/<date>)
# An OUT_DIR that already holds excite_bag reuses that excitation run (steps 2-5 only).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
out="${1:-$root/log/identify-demo/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$out"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$((RANDOM % 100 + 101))}"
recorder() {  # a parameter file pointing the recorder at one bag
  printf '/**/recorder:\n  ros__parameters:\n    output: "%s"\n' "$2" > "$1"
}
if [ -d "$out/excite_bag" ]; then
  echo "== 1. excitation run: reusing $out/excite_bag"
else
  echo "== 1. excitation run (simulated rig, lockstep) -> $out/excite_bag"
  recorder "$out/excite.yaml" "$out/excite_bag"
  "$root/scripts/identify_sim_graph.sh" --params "$out/excite.yaml" --log-dir "$out/excite_log"
fi
echo "== 2. identify"
ros2 run gastro_control identify "$out/excite_bag" --out "$out/identified_rig.yaml" \
  --plot "$out/identify_fit.png" | tee "$out/identify.txt"
echo "== 3. tune (FH-SDRE on the identified rig and its uncertainty)"
ros2 run gastro_control tune --rig-file "$out/identified_rig.yaml" --controller fh_sdre \
  --out "$out/tuned_fh_sdre.yaml" | tee "$out/tune.txt"
echo "== 4. graph runs on the same simulated plant: paper's gains, then the tuned file"
rm -rf "$out/paper_bag" "$out/tuned_bag"
recorder "$out/paper.yaml" "$out/paper_bag"
"$root/scripts/sim_graph.sh" --params "$out/paper.yaml" --log-dir "$out/paper_log"
recorder "$out/tuned.yaml" "$out/tuned_bag"
"$root/scripts/sim_graph.sh" --params "$out/tuned_fh_sdre.yaml" --params "$out/tuned.yaml" \
  --log-dir "$out/tuned_log"
echo "== 5. compare"
for run in paper tuned; do
  echo "-- $run"
  ros2 run gastro_bags analyze "$out/${run}_bag" --transient 10 2>&1 | tee "$out/${run}_analysis.txt" || true
  python - "$out/${run}_bag" <<'PY' | tee "$out/${run}_ringing.txt"
import sys
from gastro_control.tune import RINGING_DEFINITION, bag_ringing_mm
from gastro_description.rig import load_rig
ringing = bag_ringing_mm(sys.argv[1], load_rig())
print('ringing (mm): ' + ', '.join(f'{s.upper()} {v:.4f}' for s, v in ringing.items()))
print(RINGING_DEFINITION)
PY
done
echo "results in $out"
