#!/usr/bin/env bash
# make demo [FULL=1]: see scripts/demo.py. FULL=1 (--full) then prints the fidelity report:
# each of the paper's findings reproduced / not reproduced / opposite, both controller profiles
# on both plants (nominal, rig_like), repeated over seeds (gastro_sim.fidelity_report, on the
# batch ensembles, not the node graph).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/scripts/env.sh"
python "$root/scripts/demo.py" "$@"
for argument in "$@"; do
  if [[ "$argument" == "--full" ]]; then
    echo "demo: the fidelity report (python -m gastro_sim.fidelity_report; minutes)"
    exec python -m gastro_sim.fidelity_report --out "$root/bags/runs/fidelity_report.md"
  fi
done
