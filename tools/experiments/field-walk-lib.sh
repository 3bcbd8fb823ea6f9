# Shared by the field-walk scripts (field-walk-ablation.sh, field-walk-variants.sh, swing-clearance.sh, turning.sh),
# sourced from the repository root with the script's build-directory argument:
#   source tools/experiments/field-walk-lib.sh "${1:-}"
# Sets $build (the argument, $NAOWALK_BUILD_DIR or build), $sim (its naowalk-sim) and $work (a scratch directory
# removed on exit), and defines one walk of the field-walk targets and its measurement.
build=${1:-${NAOWALK_BUILD_DIR:-build}}
sim="$build"/tools/sim/naowalk-sim
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The issue-13 targets: label | vx vy vtheta | axis (1 vx, 2 vy, 3 vtheta: the column of the achieved velocity)
targets=(
  "forward 0.3|0.3 0 0|1" "backward 0.2|-0.2 0 0|1" "left 0.2|0 0.2 0|2" "right 0.2|0 -0.2 0|2"
  "turn left 2.0|0 0 2.0|3" "turn right 2.0|0 0 -2.0|3" "fwd 0.2 + turn 1.0|0.2 0 1.0|1" "fwd 0.2 + left 0.1|0.2 0.1 0|1"
)

# The velocity reached along `axis` from 3 s on (metrics.json "velocity": the robot frame of the feet, once per stride,
# as the speed sweep measures it), or "fell at T s".
measure() {
  python3 - "$1" "$2" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
v = m.get('velocity')
if m['fell']:
    print('fell at %.1f s' % m['fall_time_s'], end='')
elif v is None:
    print('–', end='')
else:
    print('%.3f' % v[('vx', 'vy', 'vtheta')[int(sys.argv[2]) - 1]], end='')
PY
}

# walk "vx vy vtheta" axis scale [naowalk-sim arguments...]: 30 s from standing with both controllers at scale × the
# request; prints measure's result.
walk() {
  local req=$1 axis=$2 scale=$3; shift 3
  local vx vy vt d="$work/run"
  read -r vx vy vt <<< "$req"
  rm -rf "$d"; mkdir -p "$d"
  awk -v a="$vx" -v b="$vy" -v c="$vt" -v k="$scale" 'BEGIN {
    printf "{\"name\":\"field-walk\",\"controller\":\"module\",\"balance\":\"both\",\"seconds\":30,\"stop_after_fall\":0.5,"
    printf "\"events\":[{\"time\":0,\"action\":\"move\",\"vx\":%g,\"vy\":%g,\"vtheta\":%g}]}\n", k * a, k * b, k * c }' > "$d/s.json"
  "$sim" --scenario "$d/s.json" --balance both --out "$d" --no-figures "$@" >/dev/null 2>&1 || true
  measure "$d/metrics.json" "$axis"
}

# The table header for the targets.
targetHeader() {
  local header="| $1 |" rule="|---|" tg
  for tg in "${targets[@]}"; do header+=" ${tg%%|*} |"; rule+="---|"; done
  echo "$header"; echo "$rule"
}
