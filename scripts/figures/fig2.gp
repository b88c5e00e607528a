# Figure 2 of Hu et al. 2004: the grains in the channel against time, one curve per run.
# Solid lines: the one-seed width sweep over the paper's widths (paper_sweep). Dashed lines: the
# runs of the five-seed ensembles at 28, 29 and 30 d (paper_ensemble) that turned dense, so the
# dilute-to-dense transition shows even when no one-seed run is dense (in the runs of
# docs/REPRODUCTION.md our critical width is about 29 d, the paper's 24 d).
# A circle marks each run's detected onset of the dense state (the onset criterion of
# docs/REPRODUCTION.md).
# Inputs, written by scripts/figures.py (tab-separated gnuplot data blocks, one per run, two blank
# lines between them, each block's first line its header: the run's label, then the column names):
#   data      the one-seed sweep: columns t (s), grains in the channel, the grains in the channel
#             on the sample nearest the onset (nan on every other sample, and in a dilute run)
#   ensemble  the dense ensemble runs, same columns (a file with no block draws none)
#   out       the PNG to write
# Drawn by scripts/figures.py; by hand, from the repository root:
#   gnuplot -e "data='docs/figures/data/fig2_sweep.tsv'; ensemble='docs/figures/data/fig2_ensemble.tsv'; out='docs/figures/fig2.png'" scripts/figures/fig2.gp
if (!exists("data")) data = "docs/figures/data/fig2_sweep.tsv"
if (!exists("ensemble")) ensemble = "docs/figures/data/fig2_ensemble.tsv"
if (!exists("out")) out = "docs/figures/fig2.png"

set datafile separator "\t"
set datafile columnheaders

# The number of runs (data blocks) in each file; a file with no block leaves STATS_blocks unset.
undefine STATS_*
stats data using 1 nooutput
n_sweep = exists("STATS_blocks") ? STATS_blocks : 0
undefine STATS_*
stats ensemble using 1 nooutput
n_ens = exists("STATS_blocks") ? STATS_blocks : 0

# Tableau 10 for the sweep, a darker set for the dense ensemble runs.
sweep_colours = "#1f77b4 #ff7f0e #2ca02c #d62728 #9467bd #8c564b #e377c2 #7f7f7f #bcbd22 #17becf"
ens_colours = "#000000 #a50026 #313695 #006837 #762a83 #b35806 #4d4d4d #c51b7d #01665e #543005"
colour(list, i) = word(list, i % words(list) + 1)
# The onset circles: a point of size 2 where the third column is a number, of size 0 (not drawn)
# where it is nan (NaN is the one value not equal to itself).
onset_size(v) = v == v ? 2 : 0

set terminal pngcairo size 1300,700 font "DejaVu Sans,12"
set output out
set title "Fig. 2: grains in the channel against time (opening D = 9.5 d, inflow 2000 grains/s)"
set xlabel "t (s)"
set ylabel "grains in the channel"
set xrange [0:*]
set yrange [0:*]
set grid
set key outside right top Left reverse samplen 3 spacing 1.1

plot keyentry title "{/:Bold one seed per width (paper\\_sweep)}", \
     for [i=0:n_sweep-1] data index i using 1:2 with lines lw 1.5 lc rgb colour(sweep_colours, i) title columnheader(1), \
     keyentry title " ", \
     keyentry title (n_ens > 0 ? "{/:Bold ensemble runs that turned dense}" : "{/:Bold no ensemble run turned dense}"), \
     for [i=0:n_ens-1] ensemble index i using 1:2 with lines lw 2.5 dt 2 lc rgb colour(ens_colours, i) title columnheader(1), \
     keyentry title " ", \
     keyentry with points pt 6 ps 2 lw 2 lc rgb "black" title "detected onset", \
     for [i=0:n_sweep-1] data index i using 1:2:(onset_size(column(3))) with points pt 6 ps variable lw 2 \
         lc rgb colour(sweep_colours, i) notitle, \
     for [i=0:n_ens-1] ensemble index i using 1:2:(onset_size(column(3))) with points pt 6 ps variable lw 2 \
         lc rgb colour(ens_colours, i) notitle
