#!/usr/bin/env bash
# Builds the node runtime and its tests with ThreadSanitizer into build-tsan/
# and runs them. Fast DDS itself is not instrumented; its internal races are
# outside this check (see docs/architecture.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIRONFLIGHT_TSAN=ON \
  "-DIRONFLIGHT_SKIP_DIRS=plant;components;safety;libs/qp;libs/estimation;tests;bench" > /dev/null
cmake --build build-tsan -j"${JOBS:-2}" --target test_runtime test_lockstep
export TSAN_OPTIONS="halt_on_error=0 second_deadlock_stack=1 suppressions=$PWD/scripts/tsan.supp ${TSAN_OPTIONS:-}"
cd build-tsan
./bin/test_runtime
./bin/test_lockstep
