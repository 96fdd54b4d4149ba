# Fig. 7 of the paper: CD and better rate by difficulty, one bar per method.
#   gnuplot -e "scripts='DIR'; data='fig7.dat'; output='fig7.png'; nm=5; thr='0.40'" fig7.gp
# scripts: this folder; data: columns difficulty, nm CD columns (mm), nm better-rate columns (%);
# nm: the number of methods; thr: the figure's threshold, as printed in its title.
if (!exists("scripts") || !exists("data") || !exists("output") || !exists("nm") || !exists("thr")) {
  print "fig7.gp: set scripts, data, output, nm and thr with -e"
  exit status 2
}
load scripts.'/style.gp'
set terminal pngcairo size 1200,560 font 'DejaVu Sans,11'
set output output
set multiplot layout 1,2 title 'Fig. 7: by difficulty (threshold '.thr.')'
set title 'Chamfer distance (mm, lower is better)'
set yrange [0:*]
plot for [i=2:nm+1] data using i:xtic(1) title columnheader(i)
set title 'Better rate (%)'
set yrange [0:100]
plot for [i=nm+2:2*nm+1] data using i:xtic(1) title columnheader(i)
unset multiplot
