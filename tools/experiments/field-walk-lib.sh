# Shared by field-walk-ablation.sh and field-walk-variants.sh (sourced): one walk of the field-walk targets and
# its measurement. Needs $sim (naowalk-sim) and $work (a scratch directory).

# The issue-13 targets: label | vx vy vtheta | axis (1 vx, 2 vy, 3 vtheta: the column of the achieved velocity)
targets=(
  "forward 0.3|0.3 0 0|1" "backward 0.2|-0.2 0 0|1" "left 0.2|0 0.2 0|2" "right 0.2|0 -0.2 0|2"
  "turn left 2.0|0 0 2.0|3" "turn right 2.0|0 0 -2.0|3" "fwd 0.2 + turn 1.0|0.2 0 1.0|1" "fwd 0.2 + left 0.1|0.2 0.1 0|1"
)

# Robot-frame velocity along `axis` from 3 s on (torso_x/y/yaw of trace.csv, the heading averaged over ±0.25 s),
# or "fell at T s".
measure() {
  awk -F, -v axis="$2" '
    NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
    { t[n] = $c["time"]; x[n] = $c["torso_x"]; y[n] = $c["torso_y"]; w[n] = $c["torso_yaw"]; f[n] = $c["fallen"]; ++n }
    END {
      for (i = 0; i < n; ++i) if (f[i] == 1) { printf "fell at %.1f s", t[i]; exit }
      i0 = 0; while (i0 < n && t[i0] < 3.0) ++i0
      fx = fy = 0
      for (k = i0; k < n - 1; ++k) {
        s = 0; m = 0; for (j = k - 25; j <= k + 25; ++j) if (j >= 0 && j < n) { s += w[j]; ++m }
        h = s / m; dx = x[k + 1] - x[k]; dy = y[k + 1] - y[k]
        fx += cos(h) * dx + sin(h) * dy; fy += -sin(h) * dx + cos(h) * dy
      }
      T = t[n - 1] - t[i0]
      v[1] = fx / T; v[2] = fy / T; v[3] = (w[n - 1] - w[i0]) / T
      printf "%.3f", v[axis]
    }' "$1"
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
  measure "$d/trace.csv" "$axis"
}

# The table header for the targets.
targetHeader() {
  local header="| $1 |" rule="|---|" tg
  for tg in "${targets[@]}"; do header+=" ${tg%%|*} |"; rule+="---|"; done
  echo "$header"; echo "$rule"
}
