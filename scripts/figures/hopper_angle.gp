# The hopper's discharge rate against the inclines' angle to the horizontal (docs/GEOMETRY.md), per
# angle the mean over the seeds of summary.json's discharge rate with its standard error.
# Inputs, written by scripts/discharge_fit.py (tab-separated, first line after the comments the
# column names):
#   data     columns angle_deg, Q_beads_per_s, se_Q, seeds
#   out      the PNG to write
# By hand, from the repository root:
#   gnuplot -e "data='docs/figures/data/hopper_angle.tsv'; out='docs/figures/hopper_angle.png'" scripts/figures/hopper_angle.gp
if (!exists("data")) data = "docs/figures/data/hopper_angle.tsv"
if (!exists("out")) out = "docs/figures/hopper_angle.png"

set datafile separator "\t"
set datafile columnheaders

set terminal pngcairo size 1000,650 font "DejaVu Sans,12"
set output out
set title "Hopper (40 d wide, opening 7 d): discharge rate against the incline angle"
set xlabel "incline angle to the horizontal (degrees); half-angle from the vertical = 90 - angle"
set ylabel "discharge rate Q (beads/s)"
set xrange [0:90]
set xtics 15
set yrange [0:*]
set grid
set key bottom right opaque box samplen 2

plot data using 1:2:3 with yerrorlines pt 7 ps 1 lw 1.5 lc rgb "#1f77b4" title "mean over seeds ± standard error"
