set terminal pngcairo size 760,640 font 'DejaVu Sans,11'
set output 'docs/training/reliability.png'
set title 'Reliability of the learned fields (held-out views)'
set xlabel 'confidence g (bin mean)'
set ylabel 'fraction positive'
set xrange [0:1]
set yrange [0:1]
set size square
set grid
set key top left box opaque
plot x title 'calibrated' lc rgb '#888888' dt 2, 'docs/training/reliability.dat' index 0 using 1:2 with linespoints pt 7 lw 2 lc rgb '#1f77b4' title 'shape field, training queries, ECE 0.011', 'docs/training/reliability.dat' index 1 using 1:2 with linespoints pt 7 lw 2 lc rgb '#d62728' title 'shape field, refined (paper), ECE 0.073', 'docs/training/reliability.dat' index 2 using 1:2 with linespoints pt 7 lw 2 lc rgb '#2ca02c' title 'shape field, refined (ours), ECE 0.163', 'docs/training/reliability.dat' index 3 using 1:2 with linespoints pt 7 lw 2 lc rgb '#9467bd' title 'scale field, training queries, ECE 0.008'
