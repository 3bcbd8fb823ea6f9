#!/usr/bin/env bash
# How much do the issue-6 results depend on the simulated robot's servo, contact and delay model?
#   tools/experiments/model-sensitivity.sh [build-dir]      (default: build; ≈ 2.5 min on 2 cores)
# For each model variant (a few keys of src/sim/sim_parameters.ini changed, everything else default) it
# runs tilt-release (open, avc) and push-walk-on-spot from 2.0 to 4.0 N·s, and writes
# tools/experiments/results/model-sensitivity.md: open loop's and the AVC's rebound reduction / settle
# time / oscillations, the smallest impulse (0.1 N·s steps) that topples open loop, avc and both, and how
# avc and both fare at open loop's. A benchmark of the model, not a test: the engine parameters stay the defaults.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-${NAOWALK_BUILD_DIR:-build}}
if [ "${NAOWALK_SENSITIVITY_ROW:-}" = "" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" --target naowalk-sim -j2 >/dev/null
fi
sim="$build"/tools/sim/naowalk-sim

leg() {  # leg() KEY VALUE: the same change on both leg servo groups
  echo "servo_leg_roll.$1=$2 servo_leg_pitch.$1=$2"
}

# One variant: "name|overrides"; prints one Markdown table row.
row() {
  local name=${1%%|*} overrides=${1#*|}
  local tmp
  tmp=$(mktemp -d)
  local params="$tmp"/sim.ini
  cp src/sim/sim_parameters.ini "$params"
  for kv in $overrides; do
    local key=${kv%%=*} value=${kv#*=}
    awk -v sec="[${key%%.*}]" -v k="${key#*.}" -v v="$value" \
      '/^\[/ {cur = $0} cur == sec && $1 == k {$0 = k " = " v; found = 1} {print}
       END {if (!found) {print "no key " sec " " k > "/dev/stderr"; exit 1}}' "$params" >"$params.new"
    mv "$params.new" "$params"
  done
  # tilt-release: "tilt-release <config> {json}"
  local tilt
  tilt=$("$sim" --sim-parameters "$params" --scenario tilt-release --no-tilt-search --no-figures --out "$tmp"/t 2>/dev/null |
    sed -nE 's/^tilt-release +([a-z]+) .*"first_rebound_reduction": ([0-9.e-]+).*"settle_time_s": ([0-9.a-z]+), "oscillations": ([0-9]+).*/\1 \2 \3 \4/p')
  local open_t avc_t
  open_t=$(echo "$tilt" | awk '$1 == "open" {printf "%.2f / %s s / %s", $2, $3, $4}')
  avc_t=$(echo "$tilt" | awk '$1 == "avc" {printf "%.2f / %s s / %s", $2, $3, $4}')
  # push-walk-on-spot prints "push-walk-on-spot <config> fell F pace_recovery_time_s P delays D".
  pushes() {  # pushes IMPULSE [--balance B]: "<config> <fell> <pace>" lines
    "$sim" --sim-parameters "$params" --scenario push-walk-on-spot --push-impulse "$@" --no-figures \
      --out "$tmp"/p 2>/dev/null | awk '$1 == "push-walk-on-spot" {print $2, $4, $6}'
  }
  first_fall() {  # the smallest impulse of 2.0, 2.1 … 4.0 N·s that topples configuration $1
    local J
    for J in $(seq 2.0 0.1 4.0); do
      if [ "$(pushes "$J" --balance "$1" | awk '{print $2}')" = 1 ]; then echo "$J"; return; fi
    done
    echo "> 4.0"
  }
  local j_open j_avc j_both at_fall="– | –"
  j_open=$(first_fall open)
  j_avc=$(first_fall avc)
  j_both=$(first_fall both)
  if [ "$j_open" != "> 4.0" ]; then
    # Only avc and both at open loop's falling impulse (the plain scenario would run all four).
    at_fall=$({ pushes "$j_open" --balance avc; pushes "$j_open" --balance both; } | awk '
      function pace(fell, p) { return fell == 1 ? "F" : (p == "null" ? "never" : p " s") }
      $1 == "avc" {a = pace($2, $3)} $1 == "both" {b = pace($2, $3)} END {print a " | " b}')
  fi
  rm -rf "$tmp"
  echo "| $name | \`${overrides:-–}\` | $open_t | $avc_t | $j_open / $j_avc / $j_both | $at_fall |"
}

if [ "${NAOWALK_SENSITIVITY_ROW:-}" != "" ]; then
  row "$NAOWALK_SENSITIVITY_ROW"
  exit 0
fi

variants=(
  "default|"
  "leg kp 40|$(leg kp 40)"
  "leg kp 60|$(leg kp 60)"
  "leg kp 120|$(leg kp 120)"
  "leg viscous ×¼|$(leg kd 0.075) $(leg damping 0.05)"
  "leg friction loss ⅙|$(leg frictionloss 0.005)"
  "contact damping ratio 0.3|contact.dampratio=0.3"
  "contact time constant 0.04 s|contact.timeconst=0.04"
  "delay 2 cycles|timing.delay_cycles=2"
  "delay 3 cycles|timing.delay_cycles=3"
  "delay 5 cycles|timing.delay_cycles=5"
  "lightly damped (kp 80)|$(leg kd 0.075) $(leg damping 0.05) $(leg frictionloss 0.005) contact.dampratio=0.3"
  "soft, lightly damped (kp 40)|$(leg kp 40) $(leg kd 0.075) $(leg damping 0.05) $(leg frictionloss 0.005) contact.dampratio=0.3"
  "kp 60, contact damping ratio 0.3|$(leg kp 60) contact.dampratio=0.3"
)
out=tools/experiments/results/model-sensitivity.md
mkdir -p "$(dirname "$out")"
rows=$(printf '%s\n' "${variants[@]}" |
  xargs -d "\n" -P "$(nproc)" -I{} env NAOWALK_SENSITIVITY_ROW={} bash "$0" "$build")
{
  echo "# Model sensitivity (tools/experiments/model-sensitivity.sh)"
  echo
  echo "Tilt-release at 0.1 rad: first-rebound reduction / settle time / oscillations. Push-walk-on-spot"
  echo "(push at 2.5 s toward +y): the smallest impulse of 2.0, 2.1 … 4.0 N·s that topples open loop / avc /"
  echo "both, and avc's and both's pace recovery at open loop's (F: fell). Engine parameters: the defaults."
  echo "Sim defaults: leg kp 80, kd 0.3, damping 0.2, friction loss 0.03; contact time constant 0.02 s,"
  echo "damping ratio 1; delay 4 cycles."
  echo
  echo "| variant | sim_parameters changed | open: reduction / settle / osc. | avc: reduction / settle / osc. | falls at [N·s]: open / avc / both | avc at open's | both at open's |"
  echo "|---|---|---|---|---|---|---|"
  # Keep the variants' order (xargs finishes them in any order).
  for v in "${variants[@]}"; do echo "$rows" | grep -F "| ${v%%|*} |"; done
} >"$out"
cat "$out"
