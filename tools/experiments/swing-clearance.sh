#!/usr/bin/env bash
# The swing sole's floor contact at the field walk's speed targets (issue 13, item 4): each target walked 30 s from
# standing with both controllers, with the defaults and with the swing foot's apex at mid-swing (swing.rise_share
# 0.5, before issue 13 item 4 was worked on). Writes a Markdown table to stdout: the ground-truth speed along the
# requested axis (as field-walk-ablation.sh measures it) and swing_clearance.py's count of steps whose swing sole
# touched the floor between its lift-off (1 mm clear) and 0.05 s before the planned touchdown, with the lowest
# clearance in that window (mm; −1 mm is a loaded sole's contact penetration) and the median apex.
#   tools/experiments/swing-clearance.sh [build-dir] > results/swing-clearance.md      (~2 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/../.."
source tools/experiments/field-walk-lib.sh "${1:-}"

echo "Each target walked 30 s from standing, balance \`both\`. Per run: speed along the requested axis (m/s, turns"
echo "rad/s), then steps whose swing sole touched the floor after lift-off / steps, lowest clearance (mm), median apex (mm)."
echo
echo "| swing.rise_share | target | speed | touching / steps | lowest | apex |"
echo "|---|---|---|---|---|---|"
for rise in default 0.5; do
  cfg="$work/cfg.ini"; printf '[engine]\n' > "$cfg"
  [ "$rise" = default ] || echo "swing.rise_share = $rise" >> "$cfg"
  for tg in "${targets[@]}"; do
    IFS='|' read -r label req axis <<< "$tg"
    speed=$(walk "$req" "$axis" 1 --config "$cfg")
    python3 tools/experiments/swing_clearance.py "$work/run/trace.csv" > "$work/clearance.txt"  # whole: head would break its pipe
    read -r _ steps _ touching _ lowest _ _ _ apex _ < "$work/clearance.txt"
    echo "| $rise | $label | $speed | $touching / $steps | $lowest | $apex |"
  done
done
