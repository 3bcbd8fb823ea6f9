# The field walk at 0.3 m/s (issue 13): sagittal CoM, ground truth against commanded and measured, with the mean
# walking speed taken out (x - v t), and the sagittal feedback (torso pitch, the support-ankle offset).
# gnuplot -e "csv='trace.csv'; png='forward_walk.png'; v=0.3; t0=10; t1=13" tools/experiments/forward_walk.gp
set datafile separator ','
set datafile missing 'nan'
set terminal pngcairo size 1100,800 noenhanced
set output png
set multiplot layout 2,1 title sprintf('naowalk-sim: forward at %.2f m/s with both controllers', v)
set key outside right
set grid
set xrange [t0:t1]
set ylabel 'x - v t [m]'
plot csv using 'time':(column('com_cmd_x') - v*column('time')) with lines lw 2 lc rgb '#1f77b4' title 'CoM commanded', \
     csv using 'time':(column('com_meas_x') - v*column('time')) with lines lw 1 lc rgb '#ff7f0e' title 'CoM measured (engine)', \
     csv using 'time':(column('com_x') - v*column('time')) with lines lw 2 lc rgb '#d62728' title 'CoM ground truth'
set xlabel 't [s]'
set ylabel '[rad]'
plot csv using 'time':'torso_pitch' with lines lw 2 lc rgb '#9467bd' title 'torso pitch (ground truth)', \
     csv using 'time':'sagittal_ankle' with lines lw 2 lc rgb '#2ca02c' title 'sagittal ankle offset (gyro balance)'
unset multiplot
