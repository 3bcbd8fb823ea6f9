#!/usr/bin/env bash
# Turning (issue 13, item 2): the velocity reached while turning, on the spot and walking, measured two ways
# (metrics.json "velocity": the feet's midpoint once per stride, what the speed sweep reports; "torso_velocity":
# the torso's robot-frame velocity), and the odometry after one full turn on the spot. Each request walked 30 s
# from standing with both controllers (the planner scales a combination into its p = 1 speed region first: the
# "walked" column, metrics.json "applied_request"). Markdown to stdout.
#   tools/experiments/turning.sh [build-dir] > results/turning.md      (~1 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/../.."
source tools/experiments/field-walk-lib.sh "${1:-}"

echo "Each request walked 30 s from standing, balance \`both\`, measured from 3 s: m/s and rad/s in the robot frame."
echo "*feet*: the robot frame, the midpoint of the soles once per stride (metrics.json \"velocity\", what the speed"
echo "sweep reports); *torso*: the ground-truth torso's (\"torso_velocity\"; it circles the feet's midpoint, 3 cm"
echo "ahead of it, when turning). *walked*: the request after the planner's p = 1 speed region."
echo
echo "| request vx vy vθ | walked | torso vx vy vθ | feet vx vy vθ | vθ ratio (feet) |"
echo "|---|---|---|---|---|"
for req in "0 0 0.5" "0 0 1.0" "0 0 1.5" "0 0 -1.5" "0 0 2.0" "0 0 -2.0" "0.2 0 1.0" "0.15 0 -1.0" "0.1 0 1.5" "0 0.1 1.0"; do
  walk "$req" 1 1 > /dev/null
  read -r ax ay at tx ty tt fx fy ft < <(python3 -c 'import json, sys
m = json.load(open(sys.argv[1])); a, t, f = m["applied_request"], m["torso_velocity"], m["velocity"]
print(" ".join("%.3f" % v[k] for v in (a, t, f) for k in ("vx", "vy", "vtheta")))' "$work/run/metrics.json")
  walked="$ax $ay $at"
  ratio=$(awk -v f="$ft" -v w="$at" 'BEGIN { printf "%.2f", f / w }')
  echo "| $req | $walked | $tx $ty $tt | $fx $fy $ft | $ratio |"
done
echo
echo "One full turn on the spot (2π / vθ s, then stop; 4 s more): ground-truth torso at the end and the module's"
echo "odometry error (getRobotPosition against the ground truth)."
echo
echo "| vθ | torso x, y (m) | turned (rad) | odometry error (m) | heading error (rad) |"
echo "|---|---|---|---|---|"
for vt in 1.0 -1.0 2.0; do
  d="$work/full"; rm -rf "$d"; mkdir -p "$d"
  T=$(awk -v v="$vt" 'BEGIN { printf "%.4f", 2 * 3.141592653589793 / (v < 0 ? -v : v) }')
  awk -v v="$vt" -v T="$T" 'BEGIN {
    printf "{\"name\":\"full-turn\",\"controller\":\"module\",\"balance\":\"both\",\"seconds\":%g,\"stop_after_fall\":0.5,", T + 4
    printf "\"events\":[{\"time\":0,\"action\":\"move\",\"vx\":0,\"vy\":0,\"vtheta\":%g},{\"time\":%g,\"action\":\"stop\"}]}\n", v, T }' > "$d/s.json"
  "$sim" --scenario "$d/s.json" --out "$d" --no-figures > /dev/null 2>&1 || true
  python3 - "$d/metrics.json" "$vt" <<'P'
import json, sys
m = json.load(open(sys.argv[1])); t = m['torso_end']; e = m['odometry_error_end']
print('| %s | %.3f, %.3f | %.3f | %.3f | %.3f |' % (sys.argv[2], t['x'], t['y'], t['yaw'], e['distance'], e['theta'])
      if not m['fell'] else '| %s | fell | | | |' % sys.argv[2])
P
done
