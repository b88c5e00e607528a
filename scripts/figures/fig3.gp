# Figure 3 of Hu et al. 2004: against the channel width, the outflow rate, the packing (area)
# fraction of the observation window (9.5 d x 8 d above the opening: the grains' disk areas over
# the window's area) and the window's granular temperature T/m,
# each the mean over the sweep's statistics interval, in three panels. Line and filled circles:
# the one-seed sweep over the paper's widths (paper_sweep). Small markers: every run of the
# five-seed ensembles at 28, 29 and 30 d (paper_ensemble), where our transition lies (in the runs
# of docs/REPRODUCTION.md our critical width is about 29 d, the paper's 24 d): open circles for
# the runs that stayed dilute, filled triangles for those that turned dense (a detected onset).
# A run of either sweep that turned dense carries the triangle. The seeds of one width are drawn
# side by side, at the width moved by a fixed step per seed (column W_plot).
# Inputs, written by scripts/figures.py (tab-separated, one header line each):
#   data      from paper_sweep/sweep.csv: columns W_d (width / d), outflow_per_s (grains/s),
#             window_density_per_d2 (1/d^2, not drawn), window_packing (area fraction),
#             window_T_over_m_J_per_kg (J/kg), stats_from_s,
#             stats_to_s (the interval of the means, s), dense (1: onset detected, 0: none)
#   ensemble  from paper_ensemble/sweep.csv: columns W_d, W_plot (where the run is drawn), seed,
#             the same means and interval, dense, onset_time_s (a header alone draws no marker)
#   out       the PNG to write
# Drawn by scripts/figures.py; by hand, from the repository root:
#   gnuplot -e "data='docs/figures/data/fig3.tsv'; ensemble='docs/figures/data/fig3_ensemble.tsv'; out='docs/figures/fig3.png'" scripts/figures/fig3.gp
if (!exists("data")) data = "docs/figures/data/fig3.tsv"
if (!exists("ensemble")) ensemble = "docs/figures/data/fig3_ensemble.tsv"
if (!exists("out")) out = "docs/figures/fig3.png"

set datafile separator "\t"
set datafile missing "nan"
set datafile columnheaders

# The interval of the means (the same for every run of a sweep), of each sweep; an ensemble
# table with no run leaves its interval unset.
stats data using "stats_from_s" nooutput
t_from = STATS_min
stats data using "stats_to_s" nooutput
t_to = STATS_max
n_ens = 0
undefine STATS_*
stats ensemble using "stats_from_s" nooutput
if (exists("STATS_records") && STATS_records > 0) {
    n_ens = STATS_records
    e_from = STATS_min
    stats ensemble using "stats_to_s" nooutput
    e_to = STATS_max
    stats ensemble using "seed" nooutput
    seeds = sprintf("seeds %d-%d", STATS_min, STATS_max)
}
dilute_title = n_ens > 0 ? sprintf("paper\\_ensemble (%s), dilute", seeds) : "no paper\\_ensemble"

interval = sprintf("t = %.2f-%.2f s", t_from, t_to)
if (n_ens > 0 && (abs(e_from - t_from) > 1e-9 || abs(e_to - t_to) > 1e-9)) \
    interval = sprintf("t = %.2f-%.2f s (paper\\_sweep), %.2f-%.2f s (paper\\_ensemble)", t_from, t_to, e_from, e_to)

# A column's value on the rows whose "dense" column is d, NaN (not drawn) on the others.
only(name, d) = column("dense") == d ? column(name) : NaN

sweep_colour = "#7e2f8e"
dilute_colour = "#2166ac"
dense_colour = "#d6604d"

set terminal pngcairo size 1600,600 font "DejaVu Sans,11"
set output out
set multiplot layout 1,3 title sprintf("Fig. 3: means over %s against the channel width (opening D = 9.5 d)", interval)
set xlabel "channel width W / d"
set xrange [19.5:30.5]
set xtics 20,2,30
set mxtics 2
set grid xtics ytics
set key opaque box samplen 3 spacing 1.15

# The five plot elements of each panel: the sweep's line, the dense marker on its dense runs, the
# ensemble's dilute and dense runs, and the paper's levels (given per panel after these).
set ylabel "outflow (grains/s)"
set yrange [0:2600]
set key bottom left
plot data using "W_d":"outflow_per_s" with linespoints pt 7 ps 1 lw 2 lc rgb sweep_colour title "paper\\_sweep (one seed)", \
     data using "W_d":(only("outflow_per_s", 1)) with points pt 9 ps 1.7 lc rgb dense_colour notitle, \
     ensemble using "W_plot":(only("outflow_per_s", 0)) with points pt 6 ps 1.3 lw 2 lc rgb dilute_colour title dilute_title, \
     ensemble using "W_plot":(only("outflow_per_s", 1)) with points pt 9 ps 1.7 lc rgb dense_colour title "turned dense (onset detected)", \
     2000 with lines dt 2 lw 2 lc rgb "#1b9e77" title "inflow 2000/s"

# The paper's dense "density of about 0.8" in two readings (issue 16): as an area fraction (0.8),
# and as 0.8 grains per d^2, which for equal disks of diameter d is an area fraction of
# 0.8 pi / 4 = 0.628.
set ylabel "window packing (area) fraction"
set yrange [0:1]
set key bottom right
plot data using "W_d":"window_packing" with linespoints pt 7 ps 1 lw 2 lc rgb sweep_colour title "paper\\_sweep (one seed)", \
     data using "W_d":(only("window_packing", 1)) with points pt 9 ps 1.7 lc rgb dense_colour notitle, \
     ensemble using "W_plot":(only("window_packing", 0)) with points pt 6 ps 1.3 lw 2 lc rgb dilute_colour title dilute_title, \
     ensemble using "W_plot":(only("window_packing", 1)) with points pt 9 ps 1.7 lc rgb dense_colour title "turned dense (onset detected)", \
     0.8 with lines dt 2 lw 2 lc rgb "#1b9e77" title "paper, dense: 0.8 as area fraction", \
     0.8 * pi / 4 with lines dt 4 lw 2 lc rgb "#313695" title "paper, dense: 0.8/d^2 (0.628)"

set ylabel "window T/m (J/kg)"
set logscale y
set yrange [0.001:1]
set format y "%g"
set key bottom left
plot data using "W_d":"window_T_over_m_J_per_kg" with linespoints pt 7 ps 1 lw 2 lc rgb sweep_colour title "paper\\_sweep (one seed)", \
     data using "W_d":(only("window_T_over_m_J_per_kg", 1)) with points pt 9 ps 1.7 lc rgb dense_colour notitle, \
     ensemble using "W_plot":(only("window_T_over_m_J_per_kg", 0)) with points pt 6 ps 1.3 lw 2 lc rgb dilute_colour title dilute_title, \
     ensemble using "W_plot":(only("window_T_over_m_J_per_kg", 1)) with points pt 9 ps 1.7 lc rgb dense_colour title "turned dense (onset detected)", \
     0.05 with lines dt 2 lw 2 lc rgb "#1b9e77" title "paper, onset: 0.05", \
     0.01 with lines dt 4 lw 2 lc rgb "#313695" title "paper, dense: 0.01"

unset multiplot
