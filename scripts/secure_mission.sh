#!/usr/bin/env bash
# The default mission flown secured (launch_configs/takeoff_square_secure.yaml),
# from a fresh keystore made from the config's own policy (generate_policy):
#   bash scripts/secure_mission.sh OUT_DIR
# writes OUT_DIR/keystore, OUT_DIR/mission_secure_policy.xml and
# OUT_DIR/mission_secure_summary.yaml and, recorded as the mission step records
# the unsecured one, OUT_DIR/mission_secure_bag; the launch's output goes to stdout.
# scripts/bench.sh runs it as its mission_secure step.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:?usage: secure_mission.sh OUT_DIR}
BIN=${IRONFLIGHT_BIN_DIR:-$PWD/build/bin}
mkdir -p "$OUT"
rm -rf "$OUT/keystore" "$OUT/mission_secure_summary.yaml" "$OUT/mission_secure_bag"
"$BIN/ironflight" security generate_policy launch_configs/takeoff_square_secure.yaml \
  --output "$OUT/mission_secure_policy.xml" --keystore "$OUT/keystore" > /dev/null
IRONFLIGHT_KEYSTORE="$OUT/keystore" "$BIN/ironflight" launch launch_configs/takeoff_square_secure.yaml \
  --record "$OUT/mission_secure_bag" --summary "$OUT/mission_secure_summary.yaml"
