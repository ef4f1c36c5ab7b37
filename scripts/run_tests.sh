#!/usr/bin/env bash
# Run every package's tests in one pytest session, isolated from any other ROS 2 traffic on
# this machine: a random ROS_DOMAIN_ID for this run and localhost-only discovery.
# Every failure counts: a failing test is never run a second time (docs/testing.md says how
# each flaky test was fixed).
#   scripts/run_tests.sh [--fast] [PYTEST ARGS...]
# --fast: only the pure cores' test files (gastro_testing.selection: no rclpy, no processes).
set -euo pipefail
cd "$(dirname "$0")/.."
selected=()
if [ "${1:-}" = "--fast" ]; then
  shift
  mapfile -t selected < <(python -m gastro_testing.selection)
  echo "tests: --fast, the pure cores' test files less their slowest tests" \
    "(gastro_testing.selection)"
fi
export ROS_DOMAIN_ID="${GASTRO_TEST_DOMAIN_ID:-$(( (RANDOM % 100) + 1 ))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export MPLBACKEND=Agg
# Lint first (configured in ruff.toml, pinned in requirements.txt): a second, not a test run.
ruff check --quiet .
echo "lint: ruff clean"
# Tests in parallel (pytest-xdist, pinned in requirements.txt), one worker per core unless
# GASTRO_TEST_WORKERS says otherwise (1: one process); each worker's graph tests take domains
# of their own (gastro_testing.processes.test_domains). Whole files go to the workers in the
# order the plugin collects them, the longest first (gastro_testing.schedule), not re-sorted
# by their number of tests.
workers="${GASTRO_TEST_WORKERS:-$(nproc)}"
parallel=()
how="one process"
if [ "$workers" -gt 1 ]; then
  if python -c 'import xdist' 2>/dev/null; then
    parallel=(-n "$workers" --dist loadfile --no-loadscope-reorder)
    how="$workers workers"
  else
    echo "tests: pytest-xdist missing, running in one process (make venv installs it)"
  fi
fi
echo "tests: ROS_DOMAIN_ID=$ROS_DOMAIN_ID, graph tests on domains ${GASTRO_TEST_DOMAINS:-1-101}," \
  "discovery LOCALHOST, $how"
# What killed earlier runs left (gastro_testing.netns, gastro_testing.shm): network namespaces
# of dead test processes with whatever runs inside them, stray two-host probes, and Fast DDS
# shared-memory files that no live process holds or maps (other sessions' are left alone).
python -m gastro_testing.netns
python -m gastro_testing.shm
exec python -m pytest "${parallel[@]}" "${selected[@]}" "$@"
