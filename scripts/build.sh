#!/usr/bin/env bash
# colcon build, skipped when nothing it reads changed since the last build of this tree; then
# numba's kernels compiled into their cache (after a build: on every core) or loaded from it.
#   scripts/build.sh        (make build runs it, in the gastro environment: scripts/env.sh)
#
# With --symlink-install the packages' Python sources and data files are symlinks into src/,
# so editing a file needs no build. A build is needed when what colcon reads changes: a
# package's package.xml, setup.py, setup.cfg or resource/ (entry points, data_files, the ament
# index), the set of files under src/ but tests (a new config file is a new symlink), the venv's
# Python, or this script. The signature of those is kept in install/.gastro-built; colcon runs
# only when it differs (a fresh clone has none: it always builds).
set -euo pipefail
cd "$(dirname "$0")/.."
stamp=install/.gastro-built

signature() {
  {
    sha1sum "$0"
    readlink -f "$(command -v python)"
    # every file's name (not its content: the symlinks keep content live; tests are not
    # installed) ...
    find src -path '*/__pycache__' -prune -o -name '*.egg-info' -prune -o -path 'src/*/test' \
      -prune -o -type f -print |
      LC_ALL=C sort
    # ... and the content of what colcon and setuptools read
    find src -path '*/__pycache__' -prune -o -type f \
      \( -name package.xml -o -name setup.py -o -name setup.cfg -o -path '*/resource/*' \) \
      -print0 | LC_ALL=C sort -z | xargs -0 sha1sum
  } | sha1sum | cut -d' ' -f1
}

wanted="$(signature)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$wanted" ] && [ -f install/setup.bash ]; then
  echo "build: nothing colcon reads changed since the last build (scripts/build.sh), skipped"
  # numba's kernels from their cache (a kernel whose source changed compiles again here)
  python -c "from gastro_sim.ensemble_batch import warm_up; warm_up()"
else
  rm -f "$stamp"
  # flock: several shells building one tree at once must not interleave install/setup.*
  lock=()
  command -v flock >/dev/null 2>&1 && lock=(flock .colcon.lock)
  "${lock[@]}" colcon --log-base log build --symlink-install \
    --event-handlers console_cohesion- summary- --base-paths src
  # the overlay now exists: a fresh clone's shell had none when it sourced scripts/env.sh
  set +u
  # shellcheck disable=SC1091
  source install/setup.bash
  set -u
  # numba's kernels compiled into their cache once, not in the first tests. A fresh clone has
  # none: ~130 s of CPU, most of it one compiled run loop per registry law, which are
  # independent: the shared kernels first, then the laws' loops on every core at once.
  python -c "from gastro_sim.ensemble_batch import warm_up; warm_up(laws=())"
  jobs="$(nproc)"
  pids=()
  for ((part = 0; part < jobs; part++)); do
    python -c "from gastro_control.registry import LAW_NAMES
from gastro_sim.ensemble_batch import warm_up
warm_up(laws=LAW_NAMES[$part::$jobs])" &
    pids+=("$!")
  done
  for pid in "${pids[@]}"; do wait "$pid"; done
fi
echo "$wanted" > "$stamp"
