#!/usr/bin/env bash
# Measured vs commanded lateral CoM while walking on the spot, open loop, on the rigid servos (before issue 12)
# and on the joints calibrated on real-joint fits (paper Fig. 8: the measured CoM runs behind the commanded one).
#   tools/experiments/com-phase.sh [build-dir]     writes figures/com_phase.png and results/com-phase.md
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-${NAOWALK_BUILD_DIR:-build}}
sim="$build"/tools/sim/naowalk-sim
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for v in rigid calibrated; do
  params=src/sim/sim_parameters.ini
  [ "$v" = rigid ] && params=src/sim/variants/rigid-servos.ini
  "$sim" --scenario walk-on-spot --balance open --seconds 8 --sim-parameters "$params" --out "$out/$v" --no-figures >/dev/null
done
# Lag (cross-correlation peak, 0-300 ms) and amplitudes over t > 2 s.
{
  echo "| model | measured CoM y behind the commanded | amplitude measured / commanded |"
  echo "|---|---|---|"
  for v in rigid calibrated; do
    awk -F, -v name="$v" 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
      $col["time"] > 2.0 { n++; y[n] = $col["com_y"]; c[n] = $col["com_cmd_y"]; sy += y[n]; sc += c[n] }
      END {
        my = sy / n; mc = sc / n; best = -1e9
        for (lag = 0; lag < 30; lag++) { s = 0; for (k = lag + 1; k <= n; k++) s += (y[k] - my) * (c[k - lag] - mc); s /= n - lag; if (s > best) { best = s; bl = lag } }
        ymin = 1e9; ymax = -1e9; cmin = 1e9; cmax = -1e9
        for (k = 1; k <= n; k++) { if (y[k] < ymin) ymin = y[k]; if (y[k] > ymax) ymax = y[k]; if (c[k] < cmin) cmin = c[k]; if (c[k] > cmax) cmax = c[k] }
        printf "| %s | %d ms | %.1f / %.1f mm |\n", name, bl * 10, 500 * (ymax - ymin), 500 * (cmax - cmin)
      }' "$out/$v/trace.csv"
  done
} > tools/experiments/results/com-phase.md
cat tools/experiments/results/com-phase.md
if command -v gnuplot >/dev/null; then
  gnuplot <<GP
set terminal pngcairo size 900,520 font ',10'
set output 'tools/experiments/figures/com_phase.png'
set datafile separator ','
set multiplot layout 2,1 title 'Walking on the spot, open loop: lateral CoM, commanded vs measured (ground truth)'
set grid
set xrange [3:5]
set ylabel 'CoM y [mm]'
set title 'rigid servos (before issue 12)'
plot '$out/rigid/trace.csv' using 'time':(1000*column('com_cmd_y')) with lines lw 2 title 'commanded', \
     '' using 'time':(1000*column('com_y')) with lines lw 2 title 'measured'
set title 'joints calibrated on real-joint fits (issue 12)'
set xlabel 't [s]'
plot '$out/calibrated/trace.csv' using 'time':(1000*column('com_cmd_y')) with lines lw 2 title 'commanded', \
     '' using 'time':(1000*column('com_y')) with lines lw 2 title 'measured'
unset multiplot
GP
fi
