# Lateral CoM: ground truth vs commanded, the measured ZMP and the push.
# gnuplot -e "csv='out/sim/walk-on-spot/trace.csv'; png='com_lateral.png'; label='walk-on-spot'" tools/sim/com_lateral.gp
if (!exists("label")) label = ''
set datafile separator ','
set datafile missing 'nan'
set terminal pngcairo size 1100,800 noenhanced
set output png
set multiplot layout 2,1 title 'naowalk-sim: lateral CoM - '.label
set key outside right
set grid
set ylabel 'lateral [m]'
plot csv using 'time':'zmp_y' with lines lw 1 lc rgb '#bbbbbb' title 'ZMP (measured)', \
     csv using 'time':'zmp_ref_y' with lines lw 1 dt 2 lc rgb '#888888' title 'ZMP reference', \
     csv using 'time':'com_cmd_y' with lines lw 2 lc rgb '#1f77b4' title 'CoM commanded', \
     csv using 'time':'com_y' with lines lw 2 lc rgb '#d62728' title 'CoM measured (ground truth)'
set xlabel 't [s]'
set ylabel 'push force [N]'
stats csv using 'push_force' nooutput
if (STATS_max - STATS_min < 1e-9) set yrange [-1:1]
set offsets graph 0, 0, 0.1, 0.1
plot csv using 'time':'push_force' with lines lw 2 lc rgb '#2ca02c' title 'push (+ left)'
unset multiplot
