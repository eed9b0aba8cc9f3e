#!/usr/bin/env bash
# The project's one C++ style (docs/style.md), checked:
#   bash scripts/style.sh            clang-format on every C/C++ file; clang-tidy's
#                                    naming check on the files changed since BASE
#   bash scripts/style.sh --fix      apply clang-format to every file instead
# BASE: IRONFLIGHT_STYLE_BASE (default HEAD~1: what the last commit changed) plus
# uncommitted changes. clang-tidy reads build/compile_commands.json (BUILD_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}
base=${IRONFLIGHT_STYLE_BASE:-HEAD~1}
fix=0
case "${1:-}" in
  --fix) fix=1 ;;
  -h|--help) sed -n 2,8p "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  "") ;;
  *) echo "style.sh: unknown argument '$1' (try --help)" >&2; exit 2 ;;
esac
for tool in clang-format clang-tidy; do
  command -v "$tool" >/dev/null || { echo "style.sh: $tool not found (bash scripts/bootstrap.sh installs it)" >&2; exit 2; }
done

mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.c')
if [ "$fix" = 1 ]; then
  clang-format -i "${files[@]}"
  echo "style.sh: formatted ${#files[@]} files"
  exit 0
fi

status=0
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "style.sh: ${#bad[@]} file(s) not clang-formatted (bash scripts/style.sh --fix):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  status=1
else
  echo "style.sh: clang-format: ${#files[@]} files clean"
fi

# Naming: the changed translation units, and for a changed header every
# translation unit that includes it.
if ! git rev-parse -q --verify "$base^{commit}" >/dev/null; then base=$(git rev-list --max-parents=0 HEAD); fi
mapfile -t changed < <({ git diff --name-only "$base" -- '*.cpp' '*.hpp'; git ls-files --others --exclude-standard '*.cpp' '*.hpp'; } | sort -u)
units=()
if [ ! -f "$build_dir/compile_commands.json" ]; then
  echo "style.sh: $build_dir/compile_commands.json missing (configure the build first)" >&2
  exit 1
fi
mapfile -t compiled < <(python3 -c 'import json,sys,os; [print(os.path.relpath(e["file"])) for e in json.load(open(sys.argv[1]))]' "$build_dir/compile_commands.json" | sort -u)
for f in "${changed[@]}"; do
  [ -f "$f" ] || continue
  case "$f" in
    *.cpp) printf '%s\n' "${compiled[@]}" | grep -qx "$f" && units+=("$f") ;;
    *.hpp)
      inc=$(basename "$f")
      for u in "${compiled[@]}"; do
        case "$u" in build/*|/*) continue ;; esac
        if grep -q "[/\"<]$inc[\">]" "$u" 2>/dev/null; then units+=("$u"); break; fi
      done ;;
  esac
done
if [ ${#units[@]} -eq 0 ]; then
  echo "style.sh: clang-tidy naming: no changed translation units since $base"
  exit $status
fi
mapfile -t units < <(printf '%s\n' "${units[@]}" | sort -u)
echo "style.sh: clang-tidy naming on ${#units[@]} translation unit(s) changed since $base"
if out=$(clang-tidy -p "$build_dir" --quiet "${units[@]}" 2>&1); then
  echo "style.sh: clang-tidy naming: clean"
else
  echo "$out" | grep -E "(warning|error):" >&2 || echo "$out" >&2
  status=1
fi
exit $status
