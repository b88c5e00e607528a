# Figure 3 of Hu et al. 2004: against the channel width, the outflow rate, the density in the
# observation window (9.5 d x 8 d above the opening) and the window's granular temperature T/m,
# each the mean over the sweep's statistics interval, one point per run of the one-seed sweep
# (paper_sweep), in three panels.
# Input, written by scripts/figures.py from paper_sweep/sweep.csv (tab-separated, one header line):
#   data  columns W_d (width / d), outflow_per_s (grains/s), window_density_per_d2 (1/d^2),
#         window_T_over_m_J_per_kg (J/kg), stats_from_s, stats_to_s (the interval of the means, s)
#   out   the PNG to write
# Drawn by scripts/figures.py; by hand, from the repository root:
#   gnuplot -e "data='docs/figures/data/fig3.tsv'; out='docs/figures/fig3.png'" scripts/figures/fig3.gp
if (!exists("data")) data = "docs/figures/data/fig3.tsv"
if (!exists("out")) out = "docs/figures/fig3.png"

set datafile separator "\t"
set datafile missing "nan"
set datafile columnheaders

# The interval of the means (the same for every run of a sweep).
stats data using "stats_from_s" nooutput
t_from = STATS_min
stats data using "stats_to_s" nooutput
t_to = STATS_max

set terminal pngcairo size 1350,460 font "DejaVu Sans,11"
set output out
set multiplot layout 1,3 title sprintf("Fig. 3: means over t = %.2f-%.2f s against the channel width (opening D = 9.5 d)", t_from, t_to)
set xlabel "channel width W / d"
set grid
set key top right opaque box

set ylabel "outflow (grains/s)"
set yrange [0:2600]
plot data using "W_d":"outflow_per_s" with linespoints pt 7 lw 2 title "paper\\_sweep, one seed", \
     2000 with lines dt 2 lw 2 title "inflow 2000/s"

set ylabel "window density (1/d^2)"
set yrange [0:1.3]
plot data using "W_d":"window_density_per_d2" with linespoints pt 7 lw 2 title "paper\\_sweep, one seed", \
     0.8 with lines dt 2 lw 2 title "paper, dense: 0.8"

set ylabel "window T/m (J/kg)"
set logscale y
set yrange [0.001:1]
set format y "%g"
plot data using "W_d":"window_T_over_m_J_per_kg" with linespoints pt 7 lw 2 title "paper\\_sweep, one seed", \
     0.05 with lines dt 2 lw 2 title "paper, onset: 0.05", \
     0.01 with lines dt 4 lw 2 lc rgb "#313695" title "paper, dense: 0.01"

unset multiplot
