# Recovery steps (issue 14): a push forward while walking on the spot with `full` (tools/sim/scenarios/
# recovery-step.json). Sagittal: the soles and the CoM (ground truth), the commanded CoM; below, the step location
# controller's capture-point error carried to the switch and its correction of the swing target (support-foot
# frame), and the torso pitch.
# gnuplot -e "csv='trace.csv'; png='recovery_step.png'; t0=2.3; t1=4.0" tools/experiments/recovery_step.gp
set datafile separator ','
set datafile missing 'nan'
set terminal pngcairo size 1100,800 noenhanced
set output png
set multiplot layout 2,1 title 'naowalk-sim: a 3.5 N s push forward while walking on the spot, full controller'
set key outside right
set lmargin 10
set rmargin 45
set grid
set xrange [t0:t1]
set ylabel 'x [m]'
plot csv using 'time':'sole_l_x' with lines lw 2 lc rgb '#7f7f7f' title 'left sole (ground truth)', \
     csv using 'time':'sole_r_x' with lines lw 2 lc rgb '#bcbd22' title 'right sole (ground truth)', \
     csv using 'time':'com_x' with lines lw 2 lc rgb '#d62728' title 'CoM (ground truth)', \
     csv using 'time':'com_cmd_x' with lines lw 2 lc rgb '#1f77b4' title 'CoM commanded (odometry)'
set xlabel 't [s]'
set ylabel '[m] / [rad]'
plot csv using 'time':'location_error_x' with lines lw 1 lc rgb '#ff7f0e' title 'capture-point error at the switch [m]', \
     csv using 'time':'location_dx' with lines lw 2 lc rgb '#2ca02c' title 'swing target moved by [m]', \
     csv using 'time':'torso_pitch' with lines lw 2 lc rgb '#9467bd' title 'torso pitch [rad]'
unset multiplot
