# Step timing (paper Fig. 7): scheduled time to the support exchange, the outer-edge bound and the delays.
# gnuplot -e "csv='.../trace.csv'; png='step_timing.png'; label='...'" tools/sim/step_timing.gp
if (!exists("label")) label = ''
set datafile separator ','
set datafile missing 'nan'
set terminal pngcairo size 1100,800 noenhanced
set output png
set multiplot layout 2,1 title 'naowalk-sim: step timing - '.label
set key outside right
set grid
set ylabel 'time [s]'
set yrange [-0.05:0.6]
plot csv using 'time':'time_to_exchange' with lines lw 2 lc rgb '#1f77b4' title 'scheduled time to exchange', \
     csv using 'time':'dt_s_min' with lines lw 1 lc rgb '#ff7f0e' title 'dt_smin (edge pivot)', \
     csv using 'time':'step_stretch' with lines lw 2 lc rgb '#2ca02c' title 'delay added to the step', \
     csv using 'time':(column('exchange') > 0 ? 0 : 1/0) with points pt 7 ps 0.8 lc rgb 'black' title 'support exchange'
set autoscale y
set xlabel 't [s]'
set ylabel 'support / force'
set y2label 'foot force [N]'
set ytics ('left' 0, 'right' 1, 'double' 2)
set yrange [-0.5:2.5]
set y2range [0:*]
set y2tics
plot csv using 'time':'support' with steps lw 2 lc rgb '#9467bd' title 'engine support', \
     csv using 'time':'force_l' axes x1y2 with lines lw 1 title 'left foot force', \
     csv using 'time':'force_r' axes x1y2 with lines lw 1 title 'right foot force'
unset multiplot
