# Accuracy against efficiency, one panel per difficulty: CD after k pushes (lines, k = 0..budget)
# and at each threshold (big points), one colour per push method.
#   gnuplot -e "scripts='DIR'; curve='tradeoff_curve.dat'; points='tradeoff_thresholds.dat';
#               output='tradeoff.png'; array diffs[2] = ['easy', 'hard'];
#               array labels[2] = ['RandomPush', 'UncertaintyGuidedPush']" tradeoff.gp
# curve and points hold one block (index) per (difficulty, method), difficulties outermost:
# columns mean motions, CD (mm), budget or threshold.
if (!exists("scripts") || !exists("curve") || !exists("points") || !exists("output") || !exists("diffs") || !exists("labels")) {
  print "tradeoff.gp: set scripts, curve, points, output and the arrays diffs and labels with -e"
  exit status 2
}
load scripts.'/style.gp'
nd = |diffs|
npm = |labels|
cols = nd > 1 ? 2 : 1
rws = (nd + 1) / 2
colors = '#1f77b4 #d62728 #2ca02c #9467bd #ff7f0e'
set terminal pngcairo size 600 * cols, 420 * rws font 'DejaVu Sans,10'
set output output
set style data linespoints
set yrange [*:*]
set xrange [0:*]
set key top right
set multiplot layout rws,cols title 'Accuracy vs efficiency: CD after k pushes (lines, k = 0..budget) and at each threshold (big points)'
do for [di=1:nd] {
  set title diffs[di]
  set xlabel 'mean motions'
  set ylabel 'CD (mm)'
  plot for [mi=1:npm] curve index (di - 1) * npm + mi - 1 using 1:2 with linespoints lw 2 pt 7 ps 0.6 \
         lc rgb word(colors, mi % 5 + 1) title labels[mi], \
       for [mi=1:npm] points index (di - 1) * npm + mi - 1 using 1:2 with points pt 5 ps 1.6 \
         lc rgb word(colors, mi % 5 + 1) notitle
}
unset multiplot
