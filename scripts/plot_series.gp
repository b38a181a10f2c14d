# Plot a simple-shear run: gnuplot -e "dir='RUN'" scripts/plot_series.gp
# Reads RUN/series.csv (columns named in its header), writes RUN/series.png.
set terminal pngcairo size 1000,700 font ',10'
set output dir.'/series.png'
set datafile separator ','
set key autotitle columnhead top right
set multiplot layout 2,2 title 'softdisk run: '.dir
set xlabel 'strain'
set ylabel 'sigma [eps/r0^2]'
plot dir.'/series.csv' using 3:4 with lines lw 1 title 'sigma'
set ylabel 'pressure [eps/r0^2]'
plot dir.'/series.csv' using 3:5 with lines lw 1 title 'p'
set ylabel 'energy per disk [eps]'
plot dir.'/series.csv' using 3:12 with lines lw 1 title 'U/N'
set ylabel 'z'
plot dir.'/series.csv' using 3:13 with lines lw 1 title 'z'
unset multiplot
