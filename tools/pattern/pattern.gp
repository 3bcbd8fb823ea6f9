# gnuplot -e "csv='out/pattern.csv'; png='out/pattern.png'" tools/pattern/pattern.gp
set datafile separator ','
set terminal pngcairo size 1100,800 noenhanced
set output png
set multiplot layout 2,1 title 'naowalk-pattern: open-loop walking pattern (preview MPC)'
set key outside right
set grid
set ylabel 'lateral [m]'
plot csv using 't':'zmp_ref_y' with lines lw 1 title 'ZMP reference', \
     csv using 't':'zmp_y' with lines lw 2 title 'ZMP (cart-table)', \
     csv using 't':'com_y' with lines lw 2 title 'CoM'
set xlabel 't [s]'
set ylabel 'height [m]'
plot csv using 't':'lfoot_z' with lines lw 2 title 'left sole z', \
     csv using 't':'rfoot_z' with lines lw 2 title 'right sole z'
unset multiplot
