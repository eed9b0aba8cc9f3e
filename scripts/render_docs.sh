#!/usr/bin/env bash
# Regenerates the generated docs from the repository:
#   docs/architecture.svg  from docs/architecture.dot (Graphviz `dot`, Debian package graphviz)
#   docs/parameters.md     the blocks between the GENERATED markers: the parameter tables
#                          from `build/bin/ironflight params --markdown` (what each component
#                          declares) and safety/rules/config/safety_defaults.yaml
# Build the ironflight target first; commit the results. test_docs_and_configs (ctest, fast)
# fails when they are out of date.
set -euo pipefail
cd "$(dirname "$0")/.."
dot -Tsvg docs/architecture.dot -o docs/architecture.svg
echo "render_docs: docs/architecture.svg"

bin="${IRONFLIGHT_BIN_DIR:-build/bin}/ironflight"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-139}" "$bin" params --markdown > "$tmp/params.md"
{ echo '```yaml'; cat safety/rules/config/safety_defaults.yaml; echo '```'; } > "$tmp/rules.md"

# replace_block BEGIN_LINE FILE: the lines between BEGIN_LINE and the next END marker become FILE.
replace_block() {
  grep -qxF "$1" docs/parameters.md || { echo "render_docs: no marker '$1' in docs/parameters.md" >&2; exit 1; }
  awk -v b="$1" -v f="$2" '
    $0 == b { print; while ((getline l < f) > 0) print l; skip = 1; next }
    skip && $0 == "<!-- END GENERATED -->" { skip = 0 }
    !skip { print }' docs/parameters.md > "$tmp/parameters.md"
  cp "$tmp/parameters.md" docs/parameters.md
}
replace_block '<!-- BEGIN GENERATED: ironflight params --markdown (scripts/render_docs.sh) -->' "$tmp/params.md"
replace_block '<!-- BEGIN GENERATED: safety/rules/config/safety_defaults.yaml (scripts/render_docs.sh) -->' "$tmp/rules.md"
echo "render_docs: docs/parameters.md ($(grep -c '^### `' "$tmp/params.md") component types)"
