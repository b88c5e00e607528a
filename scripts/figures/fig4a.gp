# Figure 4a of Hu et al. 2004: the mean contact number N in the observation window (9.5 d x 8 d
# above the opening) against the window's granular temperature T/m, one point per logged sample
# after t = 0.5 s; the least-squares fit T/m = a exp(-b N) on the dense run's branch (computed by
# scripts/figures.py) and the paper's T = 0.38 m exp(-1.55 N), with both pairs a, b in the key.
# Inputs, written by scripts/figures.py (tab-separated gnuplot data blocks, two blank lines
# between them, each block's first line its header: its label, then the column names):
#   data     the one-seed sweep's runs at the paper's widths 23.5 d and 24 d: columns N, T/m (J/kg)
#   dense    the dense run: a block of its samples left out of the fit, then a block of the fitted
#            ones (from 0.5 s before its onset, N > 0); no block when no run turned dense
#   fitdata  one block, columns a_J_per_kg, b, samples; no block when there is no fit
#   out      the PNG to write
# Drawn by scripts/figures.py; by hand, from the repository root:
#   gnuplot -e "data='docs/figures/data/fig4a_runs.tsv'; dense='docs/figures/data/fig4a_dense.tsv'; fitdata='docs/figures/data/fig4a_fit.tsv'; out='docs/figures/fig4a.png'" scripts/figures/fig4a.gp
if (!exists("data")) data = "docs/figures/data/fig4a_runs.tsv"
if (!exists("dense")) dense = "docs/figures/data/fig4a_dense.tsv"
if (!exists("fitdata")) fitdata = "docs/figures/data/fig4a_fit.tsv"
if (!exists("out")) out = "docs/figures/fig4a.png"

set datafile separator "\t"
set datafile missing "nan"
set datafile columnheaders

# Blocks in each file (a file with no block leaves STATS_blocks unset), and the fit's a and b.
undefine STATS_*
stats data using 1 nooutput
n_runs = exists("STATS_blocks") ? STATS_blocks : 0
undefine STATS_*
stats dense using 1 nooutput
n_dense = exists("STATS_blocks") ? STATS_blocks : 0
undefine STATS_*
stats fitdata using 1 nooutput
have_fit = exists("STATS_records") && STATS_records > 0
if (have_fit) { fit_a = STATS_min; stats fitdata using 2 nooutput; fit_b = STATS_min; stats fitdata using 3 nooutput; fit_n = int(STATS_min) }

# The fit's curve, or a key line saying there is none (a macro: @fit_curve in the plot below).
fit_curve = have_fit ? \
    sprintf("fit_a * exp(-fit_b * x) with lines lw 2.5 lc rgb '#b2182b' title 'fit: T/m = %.3g exp(-%.3g N) J/kg, %d samples'", fit_a, fit_b, fit_n) : \
    "keyentry title 'no fit (no dense run)'"

run_colours = "#1f77b4 #2ca02c #9467bd #8c564b"
colour(list, i) = word(list, i % words(list) + 1)

set terminal pngcairo size 1000,650 font "DejaVu Sans,12"
set output out
set title "Fig. 4a: window contact number N against window T/m (samples after t = 0.5 s)"
set xlabel "window contact number N (contacts per grain)"
set ylabel "window T/m (J/kg)"
set logscale y
set yrange [0.001:1]
set format y "%g"
set xrange [0:4]
set grid
set key top right opaque box samplen 2

plot for [i=0:n_runs-1] data index i using 1:2 with points pt 7 ps 0.5 lc rgb colour(run_colours, i) title columnheader(1), \
     for [i=0:n_dense-1] dense index i using 1:2 with points pt (i == 0 ? 6 : 9) ps (i == 0 ? 0.5 : 0.7) \
         lc rgb (i == 0 ? "#f4a582" : "#d6604d") title columnheader(1), \
     @fit_curve, \
     0.38 * exp(-1.55 * x) with lines dt 2 lw 2.5 lc rgb "black" title "paper: T/m = 0.38 exp(-1.55 N) J/kg"
