# The style every figure of run_experiment shares (loaded by fig7.gp, fig9.gp, tradeoff.gp).
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.85 border -1
set boxwidth 0.9
set grid ytics
# below the plot: never on a bar
set key outside below center horizontal maxrows 3
set datafile missing 'NaN'
