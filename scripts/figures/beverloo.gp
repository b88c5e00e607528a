# The 2D Beverloo fit of the silo discharge (docs/GEOMETRY.md): Q^(2/3) against the opening D/d,
# per opening the mean over the seeds with its standard error, and the weighted straight line
# Q^(2/3) = slope (D/d) + intercept, i.e. Q = C rho sqrt(g) (D - k d)^(3/2), with k, C and R^2 in the key.
# Inputs, written by scripts/discharge_fit.py (tab-separated, first line after the comments the
# column names):
#   data     columns D_over_d, Q_beads_per_s, se_Q, Q23, se_Q23, seeds
#   fitdata  one row: slope, intercept, k, se_k, C, se_C, R2
#   out      the PNG to write
# By hand, from the repository root:
#   gnuplot -e "data='docs/figures/data/beverloo.tsv'; fitdata='docs/figures/data/beverloo_fit.tsv'; out='docs/figures/beverloo.png'" scripts/figures/beverloo.gp
if (!exists("data")) data = "docs/figures/data/beverloo.tsv"
if (!exists("fitdata")) fitdata = "docs/figures/data/beverloo_fit.tsv"
if (!exists("out")) out = "docs/figures/beverloo.png"

set datafile separator "\t"
set datafile columnheaders

stats fitdata using 1 nooutput; fit_a = STATS_min
stats fitdata using 2 nooutput; fit_b = STATS_min
stats fitdata using 3 nooutput; fit_k = STATS_min
stats fitdata using 4 nooutput; fit_sk = STATS_min
stats fitdata using 5 nooutput; fit_C = STATS_min
stats fitdata using 6 nooutput; fit_sC = STATS_min
stats fitdata using 7 nooutput; fit_r2 = STATS_min

set terminal pngcairo size 1000,650 font "DejaVu Sans,12"
set output out
set title "Silo discharge (40 d wide): Q^{2/3} against the opening, 2D Beverloo fit"
set xlabel "opening D/d"
set ylabel "Q^{2/3} ((beads/s)^{2/3})"
set xrange [0:13]
set yrange [0:*]
set grid
set key top left opaque box samplen 2

plot fit_a * x + fit_b with lines lw 2 lc rgb "#b2182b" \
         title sprintf("fit: k = %.2f ± %.2f, C = %.3f ± %.3f, R^2 = %.4f", fit_k, fit_sk, fit_C, fit_sC, fit_r2), \
     data using 1:4:5 with yerrorbars pt 7 ps 1 lc rgb "#1f77b4" title "mean over seeds ± standard error"
