#!/usr/bin/env bash
# Bootstraps, builds and runs the whole test suite. This is the README's test
# command and what .ci/run calls.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j2
# One style (docs/style.md): formatting of every file, naming of what the last commit changed.
bash scripts/style.sh
cd build
ctest --output-on-failure -j2 "$@"
