# Torso roll rate (paper Fig. 6) and the sole angles.
# gnuplot -e "csv='.../trace.csv'; png='roll_rate.png'; label='...'" tools/sim/roll_rate.gp
if (!exists("label")) label = ''
set datafile separator ','
set datafile missing 'nan'
set terminal pngcairo size 1100,800 noenhanced
set output png
set multiplot layout 2,1 title 'naowalk-sim: torso roll rate - '.label
set key outside right
set grid
set ylabel 'roll rate [rad/s]'
plot csv using 'time':'gyro_x' with lines lw 1 lc rgb '#bbbbbb' title 'gyro x (sensor)', \
     csv using 'time':'roll_rate' with lines lw 2 lc rgb '#d62728' title 'torso roll rate (ground truth)'
set xlabel 't [s]'
set ylabel 'angle [rad]'
plot csv using 'time':'sole_roll_l' with lines lw 2 title 'left sole roll', \
     csv using 'time':'sole_roll_r' with lines lw 2 title 'right sole roll', \
     csv using 'time':'sole_angle' with lines lw 1 dt 2 title 'estimated sole angle', \
     csv using 'time':'torso_roll' with lines lw 1 title 'torso roll'
unset multiplot
