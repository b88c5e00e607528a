# Figure 4b of Hu et al. 2004: the contact orientation P = <sin^2 alpha> in the observation
# window (9.5 d x 8 d above the opening; alpha the angle between the line of centres of two touching
# grains and the horizontal, over the contacts with a window grain) against time. P = 0.5 is
# isotropic, P < 0.5 mostly horizontal chains. The paper shows its dilute 23.5 d run here
# (P mostly above 0.5, fast changes); we draw our 23.5 d run and, beside it, the dense run of Fig. 4a
# (whether our 23.5 d run is dilute or dense: docs/REPRODUCTION.md).
# Input, written by scripts/figures.py (tab-separated gnuplot data blocks, two blank lines between
# them, each block's first line its header: the run's label, then "window_sin2"):
#   data  a block of the one-seed sweep's 23.5 d run, then (when a run turned dense) one of the
#         dense run: columns t (s), P (nan: no contact in the window)
#   out   the PNG to write
# Drawn by scripts/figures.py; by hand, from the repository root:
#   gnuplot -e "data='docs/figures/data/fig4b.tsv'; out='docs/figures/fig4b.png'" scripts/figures/fig4b.gp
if (!exists("data")) data = "docs/figures/data/fig4b.tsv"
if (!exists("out")) out = "docs/figures/fig4b.png"
fig_title = "Fig. 4b: window contact orientation against time (the paper's dilute run: 23.5 d)"

set datafile separator "\t"
set datafile missing "nan"
set datafile columnheaders

undefine STATS_*
stats data using 1 nooutput
n_runs = exists("STATS_blocks") ? STATS_blocks : 0

run_colours = "#1f77b4 #d6604d"

set terminal pngcairo size 1250,480 font "DejaVu Sans,12"
set output out
set title fig_title
set xlabel "t (s)"
set ylabel "window <sin^2 {/Symbol a}>"
set yrange [0:1]
set xrange [0:*]
set grid
set key outside right top vertical Left reverse samplen 3

plot for [i=0:n_runs-1] data index i using 1:2 with lines lw 1.2 \
         lc rgb word(run_colours, i % 2 + 1) title columnheader(1), \
     0.5 with lines dt 2 lw 2 lc rgb "black" title "isotropic, 0.5"
