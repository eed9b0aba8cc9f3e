#!/usr/bin/env bash
# Bootstraps, builds and runs the main job. This is the README's run command.
# The run is recorded (rosbag2, recordings/<name>_<stamp>/, docs/recording.md) and
# a flight report is made from the recording (<bag>/report/report.html). Extra
# arguments go to 'ironflight launch' (e.g. --duration 10, --manual).
# IRONFLIGHT_LAUNCH=<file> runs another launch config; IRONFLIGHT_RECORD=0 skips
# the recording and the report. Exit code: the launch's (non-zero when the
# mission failed or the supervisor shut it down).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
cmake --build build -j2 --target ironflight
config="${IRONFLIGHT_LAUNCH:-launch_configs/takeoff_square.yaml}"
if [ "${IRONFLIGHT_RECORD:-1}" = "0" ]; then
  exec build/bin/ironflight launch "$config" "$@"
fi
bag="recordings/$(basename "$config" .yaml)_$(date +%Y%m%d_%H%M%S)"
rc=0
build/bin/ironflight launch "$config" --record "$bag" "$@" || rc=$?
if [ -f "$bag/metadata.yaml" ]; then
  echo "recording: $bag"
  if build/bin/ironflight report "$bag" -o "$bag/report"; then
    echo "report: $bag/report/report.html"
  else
    echo "report: not made (see above)" >&2
  fi
fi
exit "$rc"
