#!/usr/bin/env bash
# The field walk's additions switched off one at a time (issue 13, "an on/off table at the speed targets"):
# each of the issue's speed targets walked 30 s from standing with both controllers, with the defaults and with
# one addition reverted to its value before issue 13. Writes a Markdown table to stdout: the ground-truth speed
# along the requested axis (the robot frame of the feet, from 3 s to the end; turns in rad/s) or "fell at T s".
#   tools/experiments/field-walk-ablation.sh [build-dir] > results/field-walk-ablation.md
set -euo pipefail
cd "$(dirname "$0")/../.."
source tools/experiments/field-walk-lib.sh "${1:-}"

# name | engine settings of the variant ("" = the defaults)
variants=(
  "defaults|"
  "no ZMP lead (zmp.lead_time 0)|zmp.lead_time = 0"
  "6 mm lift (swing.step_height 0.006)|swing.step_height = 0.006"
  "travel share 1 (swing.travel_share 1)|swing.travel_share = 1"
  "no AVC lead walking (avc.walking_rate_time 0)|avc.walking_rate_time = 0"
  "no sagittal gyro balance (sagittal.enabled false)|sagittal.enabled = false"
  "paper halfway rule (timing.halfway_fraction 0.45)|timing.halfway_fraction = 0.45"
  "tight E_t margin (calibration.margin 0.001)|calibration.margin = 0.001"
  "no acceleration limits (planner.max_acceleration_* 0)|planner.max_acceleration_x = 0;planner.max_acceleration_y = 0;planner.max_acceleration_theta = 0"
  "no turning stance (planner.turning_stance false)|planner.turning_stance = false"
)
echo "Each target walked 30 s from standing, balance \`both\`; ground-truth speed along the requested axis (m/s,"
echo "turns rad/s; robot frame of the feet, from 3 s), or the fall. One addition of issue 13 reverted per row."
echo
targetHeader "variant"
for v in "${variants[@]}"; do
  name=${v%%|*}; settings=${v#*|}
  cfg="$work/cfg.ini"; printf '[engine]\n' > "$cfg"; IFS=';' read -ra kv <<< "$settings"
  for s in "${kv[@]}"; do [ -n "$s" ] && echo "$s" >> "$cfg"; done
  row="| $name |"
  for tg in "${targets[@]}"; do
    IFS='|' read -r label req axis <<< "$tg"
    row+=" $(walk "$req" "$axis" 1 --config "$cfg") |"
  done
  echo "$row"
done
