#!/usr/bin/env bash
# Bootstraps, builds and runs the main job. This is the README's run command.
# Extra arguments go to 'ironflight launch' (e.g. --duration 10, --manual).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null
cmake --build build -j2 --target ironflight
exec build/bin/ironflight launch "${IRONFLIGHT_LAUNCH:-launch_configs/takeoff_square.yaml}" "$@"
