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
echo "tests: ROS_DOMAIN_ID=$ROS_DOMAIN_ID, discovery LOCALHOST"
exec python -m pytest "$@"
