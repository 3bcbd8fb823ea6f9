#!/usr/bin/env bash
# Robustness of the field walk (issue 13 item 6): 80 % of each speed target walked 30 s from standing with both
# controllers, in every variant of the simulated robot in tools/experiments/model-variants.ini (the issue-12
# model-sensitivity variants, worn joint play included). Writes a Markdown table to stdout.
#   tools/experiments/field-walk-variants.sh [build-dir] > results/field-walk-variants.md
# The last row: the worn variant again, with the worn robot's parameter file tools/robot/worn-joints.ini.
set -euo pipefail
cd "$(dirname "$0")/../.."
source tools/experiments/field-walk-lib.sh "${1:-}"

echo "80 % of each target walked 30 s from standing, balance \`both\`, per model variant (model-variants.ini):"
echo "ground-truth speed along the requested axis (m/s, turns rad/s; robot frame of the feet, from 3 s), or the fall."
echo
targetHeader "model variant"
# Each section of model-variants.ini ("group.key = value" lines) as a naowalk-sim parameter file ([group] key = value).
awk '/^\[/ { name = substr($0, 2, length($0) - 2); print "@" name; next }
     /^[a-z_]+\.[a-z_]+ *=/ { split($0, kv, "="); split(kv[1], gk, "."); gsub(/ /, "", gk[2]); print gk[1] "|" gk[2] "|" kv[2] }' \
  tools/experiments/model-variants.ini > "$work/variants.txt"
# variantRow NAME [naowalk-sim arguments...]: one table row, every target walked at 80 % with those arguments.
variantRow() {
  local row="| $1 |" tg label req axis; shift
  for tg in "${targets[@]}"; do
    IFS='|' read -r label req axis <<< "$tg"
    row+=" $(walk "$req" "$axis" 0.8 "$@") |"
  done
  echo "$row"
}
names=(); while IFS= read -r l; do [[ $l == @* ]] && names+=("${l#@}"); done < "$work/variants.txt"
for name in "${names[@]}"; do
  file="$work/variant.ini"; : > "$file"
  awk -v n="$name" '$0 == "@" n { on = 1; next } /^@/ { on = 0 } on { split($0, f, "|"); printf "[%s]\n%s = %s\n", f[1], f[2], f[3] }' \
    "$work/variants.txt" > "$file"
  args=(); [ -s "$file" ] && args=(--sim-parameters "$file")
  variantRow "$name" "${args[@]}"
done
variantRow "play worn (5°), tools/robot/worn-joints.ini" \
  --sim-parameters src/sim/variants/play-worn.ini --config tools/robot/worn-joints.ini
