#!/usr/bin/env bash
# Run every package's tests in one pytest session, isolated from any other ROS 2 traffic on
# this machine: a random ROS_DOMAIN_ID for this run and localhost-only discovery.
set -euo pipefail
cd "$(dirname "$0")/.."
export ROS_DOMAIN_ID="${GASTRO_TEST_DOMAIN_ID:-$(( (RANDOM % 100) + 1 ))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export MPLBACKEND=Agg
# Lint first (configured in ruff.toml, pinned in requirements.txt): a second, not a test run.
ruff check --quiet .
echo "lint: ruff clean"
echo "tests: ROS_DOMAIN_ID=$ROS_DOMAIN_ID, graph tests on domains ${GASTRO_TEST_DOMAINS:-1-101}," \
  "discovery LOCALHOST"
# What killed earlier runs left (gastro_testing.netns, gastro_testing.shm): network namespaces
# of dead test processes with whatever runs inside them, stray two-host probes, and Fast DDS
# shared-memory files that no live process holds or maps (other sessions' are left alone).
python -m gastro_testing.netns
python -m gastro_testing.shm
# Graph tests (real nodes over DDS, a browser, network namespaces) still fail now and then on a
# loaded 2-core machine. A run with at most 5 failures runs just those tests once more, on their
# own, and says so; the second run decides. More failures than that are a regression: no rerun.
log=$(mktemp)
trap 'rm -f "$log"' EXIT
set +e
python -m pytest "$@" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
if [ "$status" -eq 1 ]; then
  mapfile -t failed < <(sed -n 's/^\(FAILED\|ERROR\) \([^ ]*\).*/\2/p' "$log" | sort -u)
  if [ "${#failed[@]}" -ge 1 ] && [ "${#failed[@]}" -le 5 ]; then
    echo "tests: ${#failed[@]} failed; running them once more on their own: ${failed[*]}"
    python -m pytest "${failed[@]}"
    exit $?
  fi
fi
exit "$status"
