#!/bin/sh
# written by run_experiment (plots.cpp); run from this directory: sh gnuplot.sh
set -e
gnuplot -e 'scripts="/work/main/apps/run_experiment/plots"; data="fig7.dat"; output="fig7.png"; nm=3; thr="0.15"' '/work/main/apps/run_experiment/plots/fig7.gp'
gnuplot -e 'scripts="/work/main/apps/run_experiment/plots"; data="fig9.dat"; output="fig9.png"; nm=3; thr="0.15"' '/work/main/apps/run_experiment/plots/fig9.gp'
gnuplot -e 'scripts="/work/main/apps/run_experiment/plots"; curve="tradeoff_curve.dat"; points="tradeoff_thresholds.dat"; output="tradeoff.png"; array diffs[2] = ["hard", "challenging"]; array labels[2] = ["UncertaintyGuidedPush", "RandomPush"]' '/work/main/apps/run_experiment/plots/tradeoff.gp'
