#!/usr/bin/env bash
# The bench runner: runs every benchmark program with the arguments its goal is
# measured with, and prints one table (figure, goal, value, ratio, met) and a
# machine line. The figures and goals are listed in bench/goals.tsv.
#
#   bash scripts/bench.sh                 run all steps, print the table
#   bash scripts/bench.sh --write-docs    ... and write docs/benchmarks.md and the README's
#                                         status table from it
#   bash scripts/bench.sh --only a,b      run only these steps (names below)
#
# Needs a build (bash scripts/test.sh, or cmake --build build). Each step's full
# output is kept in build/bench/<step>.txt. DDS traffic stays on loopback (the
# framework's default); ROS_DOMAIN_ID defaults to 77 here.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD

usage() {
  sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'
  echo "steps: transport qp estimators plant mission mission_unrecorded mission_multiprocess mission_secure mpc closed_loop fault_matrix"
}

WRITE_DOCS=0
ONLY=""
while [ $# -gt 0 ]; do
  case "$1" in
    --write-docs) WRITE_DOCS=1 ;;
    --only) shift; [ $# -gt 0 ] || { echo "bench.sh: --only needs a list of steps" >&2; exit 2; }; ONLY="$1" ;;
    --only=*) ONLY="${1#--only=}" ;;
    -h|--help) usage; exit 0 ;;
    *) echo "bench.sh: unknown argument '$1' (--help)" >&2; exit 2 ;;
  esac
  shift
done

if [ "$WRITE_DOCS" = 1 ] && [ -n "$ONLY" ]; then
  echo "bench.sh: --write-docs runs every step (docs/benchmarks.md is one run's table); drop --only" >&2
  exit 2
fi

BIN="$ROOT/build/bin"
[ -x "$BIN/ironflight" ] || { echo "bench.sh: no build in build/ (run: bash scripts/test.sh)" >&2; exit 2; }
OUT="$ROOT/build/bench"
mkdir -p "$OUT"
export IRONFLIGHT_SOURCE_DIR="$ROOT"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-77}"

STEPS=(transport qp estimators plant mission mission_unrecorded mission_multiprocess mission_secure mpc closed_loop fault_matrix)
if [ -n "$ONLY" ]; then
  IFS=',' read -r -a STEPS <<< "$ONLY"
  for s in "${STEPS[@]}"; do
    case " transport qp estimators plant mission mission_unrecorded mission_multiprocess mission_secure mpc closed_loop fault_matrix " in
      *" $s "*) ;;
      *) echo "bench.sh: unknown step '$s' (steps: transport qp estimators plant mission mission_unrecorded mission_multiprocess mission_secure mpc closed_loop fault_matrix)" >&2; exit 2 ;;
    esac
  done
fi

# The command of each step; its `key: value` lines go to build/bench/<step>.txt.
command_of() {
  case "$1" in
    transport) echo "$BIN/bench_transport --security" ;;
    qp) echo "$BIN/bench_qp" ;;
    estimators) echo "$BIN/bench_estimators" ;;
    plant) echo "$BIN/bench_plant 20 --repeat 3" ;;
    mission) echo "$BIN/ironflight launch launch_configs/takeoff_square.yaml --record $OUT/mission_bag --summary $OUT/mission_summary.yaml" ;;
    mission_unrecorded) echo "$BIN/ironflight launch launch_configs/takeoff_square.yaml --summary $OUT/mission_unrecorded_summary.yaml" ;;
    mission_multiprocess) echo "$BIN/ironflight launch launch_configs/takeoff_square_multiprocess.yaml --summary $OUT/mission_multiprocess_summary.yaml" ;;
    mission_secure) echo "bash $ROOT/scripts/secure_mission.sh $OUT" ;;
    mpc) echo "$BIN/bench_mpc --recording $OUT/mission_bag --repeat 3" ;;
    closed_loop) echo "$BIN/bench_closed_loop_flight" ;;
    fault_matrix) echo "$BIN/fault_matrix -j 2" ;;
  esac
}

# Figures a program prints in another form, as `key: value` lines.
derive() {
  local step=$1 file=$2
  case "$step" in
    mission)
      local y="$OUT/mission_summary.yaml"
      [ -f "$y" ] || return 0
      awk '
        /^result:/ { print "mission_ok: " ($2 == "OK" ? 1 : 0) }
        /^real_time_factor:/ { printf "mission_rtf: %.2f\n", $2 }
        /^tracking:/ { t = 1; next }
        /^[a-z]/ { t = 0 }
        t && /^  com_rmse_m:/ { r = 1; next }
        t && /^  [a-z]/ { r = 0 }
        t && r && /^    [xyz]:/ { if ($2 > m) m = $2 }
        t && /^  max_attitude_error_deg:/ { printf "mission_attitude_max_error_deg: %.3f\n", $2 }
        END { printf "mission_com_rmse_max_axis_m: %.4f\n", m }
      ' "$y" >> "$file" ;;
    mission_unrecorded | mission_multiprocess)
      # The same mission without recording, and with one process per component: its result and real-time factor.
      local y="$OUT/${step}_summary.yaml"
      [ -f "$y" ] || return 0
      awk -v k="$step" '/^result:/ { print k "_ok: " ($2 == "OK" ? 1 : 0) }
           /^real_time_factor:/ { printf "%s_rtf: %.2f\n", k, $2 }' "$y" >> "$file" ;;
    mission_secure)
      # Its figures against the unsecured mission's (the mission step's summary): lockstep makes them equal.
      local s="$OUT/mission_secure_summary.yaml" y="$OUT/mission_summary.yaml"
      [ -f "$s" ] || return 0
      awk '/^result:/ { print "mission_secure_ok: " ($2 == "OK" ? 1 : 0) }
           /^real_time_factor:/ { printf "mission_secure_rtf: %.2f\n", $2 }' "$s" >> "$file"
      [ -f "$y" ] || return 0
      local figures='^(real_time_factor|wall_duration_s|launch|launch_file|bag):|^ *line:'
      if diff <(grep -Ev "$figures" "$y") <(grep -Ev "$figures" "$s") > /dev/null; then
        echo "mission_secure_same_figures: 1" >> "$file"
      else
        echo "mission_secure_same_figures: 0" >> "$file"
      fi
      awk -v a="$(awk '/^wall_duration_s:/ { print $2 }' "$y")" -v b="$(awk '/^wall_duration_s:/ { print $2 }' "$s")" \
        'BEGIN { if (a > 0) printf "mission_secure_wall_ratio: %.3f\n", b / a }' >> "$file" ;;
    fault_matrix)
      awk '
        /^[0-9]+ passed, [0-9]+ failed$/ { print "fault_cells_passed: " $1; print "fault_cells_failed: " $3 }
        /^wall time [0-9]+ s/ { print "fault_matrix_wall_s: " $3 }
        /cells per minute$/ { print "fault_matrix_cells_per_minute: " $(NF-3) }
      ' "$file" > "$file.derived"
      cat "$file.derived" >> "$file"; rm -f "$file.derived" ;;
  esac
}

load() { cut -d' ' -f1-3 /proc/loadavg; }
LOAD_BEFORE=$(load)
START=$(date +%s)
for step in "${STEPS[@]}"; do
  cmd=$(command_of "$step")
  file="$OUT/$step.txt"
  [ "$step" = mission ] && rm -rf "$OUT/mission_bag" "$OUT/mission_summary.yaml"
  rm -f "$OUT/${step}_summary.yaml"
  if [ "$step" = mpc ] && [ ! -d "$OUT/mission_bag" ]; then
    echo "[bench] mpc: no recorded mission in $OUT/mission_bag (run the mission step first)" >&2
    : > "$file"
    continue
  fi
  echo "[bench] $step: $cmd" >&2
  t0=$(date +%s)
  set +e
  $cmd > "$file" 2> "$file.stderr"
  rc=$?
  set -e
  derive "$step" "$file"
  echo "[bench] $step: exit $rc, $(( $(date +%s) - t0 )) s (output: ${file#$ROOT/})" >&2
done
LOAD_AFTER=$(load)

CPU=$(awk -F': ' '/^model name/ { print $2; exit }' /proc/cpuinfo)
MACHINE="machine: ${CPU:-unknown CPU}, $(nproc) cores, load average before ${LOAD_BEFORE}, after ${LOAD_AFTER}, $(( $(date +%s) - START )) s in all"

# The table: one row per goal line whose step ran.
TABLE=$(
  echo "| figure | what | goal | value | ratio | met |"
  echo "|---|---|---|---|---|---|"
  grep -v '^#' bench/goals.tsv | while IFS=$'\t' read -r step key cmp goal unit what; do
    [ -n "$step" ] || continue
    case " ${STEPS[*]} " in *" $step "*) ;; *) continue ;; esac
    value=$(awk -v k="$key" -F': ' '$1 == k { v = $2 } END { print v }' "$OUT/$step.txt" 2>/dev/null | awk '{ print $1 }')
    u=""; [ "$unit" = "-" ] || u=" $unit"
    if [ -z "$value" ]; then
      echo "| \`$key\` | $what | $cmp $goal$u | (not printed) | - | no |"
      continue
    fi
    awk -v key="$key" -v what="$what" -v cmp="$cmp" -v goal="$goal" -v u="$u" -v v="$value" 'BEGIN {
      g = goal + 0; x = v + 0
      met = (cmp == "<=") ? (x <= g) : (cmp == ">=") ? (x >= g) : (x == g)
      ratio = (g != 0) ? sprintf("%.3f", x / g) : "-"
      printf "| `%s` | %s | %s %s%s | %s | %s | %s |\n", key, what, cmp, goal, u, v, ratio, met ? "yes" : "no"
    }'
  done
)
echo
echo "$TABLE"
echo
echo "$MACHINE"

if [ "$WRITE_DOCS" = 1 ]; then
  COMMIT=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
  DIRTY=""; git diff --quiet HEAD 2>/dev/null || DIRTY=" (with uncommitted changes)"
  {
    echo "# Benchmarks"
    echo
    echo "Made by \`bash scripts/bench.sh --write-docs\` on $(date -u +%Y-%m-%d) at commit ${COMMIT}${DIRTY}; do not edit by hand."
    echo
    cat bench/benchmarks_intro.md
    echo
    echo "$TABLE"
    echo
    echo "$MACHINE"
    echo
    echo "Steps run: ${STEPS[*]}."
  } > docs/benchmarks.md
  # The README's status table: the same table between its two markers.
  block=$(printf '%s\n\n%s\n\n%s' "Measured on $(date -u +%Y-%m-%d) at commit ${COMMIT}${DIRTY}." "$TABLE" "$MACHINE")
  BLOCK="$block" awk '
    /<!-- bench-table:start -->/ { print; print ENVIRON["BLOCK"]; skip = 1; next }
    /<!-- bench-table:end -->/ { skip = 0 }
    !skip
  ' README.md > README.md.new && mv README.md.new README.md
  echo "[bench] wrote docs/benchmarks.md and the README's status table" >&2
fi
