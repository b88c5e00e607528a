# The width x opening phase diagram (issue 16; docs/PHASE.md): the fraction of runs that turned
# dense at each (W, D) as coloured cells, the critical width W_c(D) (half the runs dense) with its
# standard error, and the paper's point (24 d at 9.5 d).
# Inputs, written by scripts/phase_diagram.py (comma-separated with a header line):
#   points  W_over_d, D_over_d, runs, dense, fraction, std_error
#   wc      D_over_d, Wc_over_d, std_error, method
#   out     the PNG to write
# By hand, from the repository root:
#   gnuplot -e "points='docs/figures/data/phase_points.csv'; wc='docs/figures/data/phase_wc.csv'; out='docs/figures/phase_diagram.png'" scripts/figures/phase.gp
if (!exists("points")) points = "docs/figures/data/phase_points.csv"
if (!exists("wc")) wc = "docs/figures/data/phase_wc.csv"
if (!exists("out")) out = "docs/figures/phase_diagram.png"
if (!exists("dw")) dw = 2.0   # half the cell's width, d (the grid's W spacing / 2)
if (!exists("dd")) dd = 0.25  # half the cell's height, d (rows 0.5 d apart near the boundary)

set datafile separator ","
set datafile columnheaders
set terminal pngcairo size 1000,700 font "DejaVu Sans,12"
set output out
set title "Fraction of runs that turn dense within 7.5 s (dense/runs per cell), and the critical width W_c(D)"
set xlabel "channel width W/d"
set ylabel "opening D/d"
set xrange [15.5:36.5]
set yrange [6.8:12.2]
set cbrange [0:1]
set cblabel "fraction dense"
set palette defined (0 "#2166ac", 0.5 "#f7f7f7", 1 "#b2182b")
set key bottom right opaque box
set samples 2
plot points using 1:2:($1-dw):($1+dw):($2-dd):($2+dd):5 with boxxyerror fs solid 0.9 noborder lc palette notitle, \
     points using 1:2:(sprintf("%d/%d", $4, $3)) with labels font ",9" notitle, \
     wc using 2:1:3 with xerrorbars pt 7 ps 1.3 lw 2 lc rgb "black" title "W_c(D) +- standard error", \
     "+" using (24):(9.5) every ::0::0 with points pt 12 ps 2.5 lw 2 lc rgb "#1b7837" title "the paper: 24 d at 9.5 d"
