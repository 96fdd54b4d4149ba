# Fig. 9 of the paper: CD and better rate per challenging scene, one bar per method.
#   gnuplot -e "scripts='DIR'; data='fig9.dat'; output='fig9.png'; nm=5; thr='0.40'" fig9.gp
# scripts: this folder; data: columns scene, nm CD columns (mm), nm better-rate columns (%);
# nm: the number of methods; thr: the figure's threshold, as printed in its title.
if (!exists("scripts") || !exists("data") || !exists("output") || !exists("nm") || !exists("thr")) {
  print "fig9.gp: set scripts, data, output, nm and thr with -e"
  exit status 2
}
load scripts.'/style.gp'
set terminal pngcairo size 1200,800 font 'DejaVu Sans,11'
set output output
set multiplot layout 2,1 title 'Fig. 9: challenging scenes (threshold '.thr.')'
set title 'Chamfer distance (mm)'
set yrange [0:*]
plot for [i=2:nm+1] data using i:xtic(1) title columnheader(i)
set title 'Better rate (%)'
set yrange [0:100]
plot for [i=nm+2:2*nm+1] data using i:xtic(1) title columnheader(i)
unset multiplot
