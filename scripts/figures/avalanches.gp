# Avalanche sizes of the clogging sweep (docs/GEOMETRY.md, "Clogging: avalanche sizes"): left,
# the complementary cumulative distribution P(S >= s) per opening on a log scale against s / <s>
# (an exponential tail is a straight line, of slope -1 for a pure exponential law); right, the
# mean avalanche size against the opening with its standard error, on a log scale. Inputs,
# written by scripts/avalanches.py (tab-separated):
#   ccdf   blocks: a title line, then s, P(S >= s), s / <s>
#   cases  case, x_si (the opening, m), runs, avalanches, mean, se_mean, ...
#   d      the grain diameter, m (0.002)
#   out    the PNG to write
# By hand, from the repository root:
#   gnuplot -e "ccdf='docs/figures/data/avalanches_ccdf.tsv'; cases='docs/figures/data/avalanches_cases.tsv'; out='docs/figures/avalanches.png'" scripts/figures/avalanches.gp
if (!exists("ccdf")) ccdf = "docs/figures/data/avalanches_ccdf.tsv"
if (!exists("cases")) cases = "docs/figures/data/avalanches_cases.tsv"
if (!exists("out")) out = "docs/figures/avalanches.png"
if (!exists("d")) d = 0.002

set datafile separator "\t"
set terminal pngcairo size 1300,560 font "DejaVu Sans,12"
set output out
set multiplot layout 1,2
set title "Avalanche sizes between clogs"
set xlabel "avalanche size over the mean, s / <s>"
set ylabel "P(S >= s)"
set logscale y
set grid
set key top right opaque box
stats ccdf using 1 nooutput
plot for [i=0:STATS_blocks-1] ccdf index i using 3:2 with linespoints pt 7 ps 0.6 title columnheader(1), \
     exp(-x) with lines dt 2 lc rgb "black" title "exp(-s / <s>)"
set title "Mean avalanche size against the opening"
set xlabel "opening D/d"
set ylabel "mean avalanche size (grains)"
set key top left
set offsets 0.1, 0.1, 0, 0
set yrange [*:*]
set datafile columnheaders
plot cases using ($2/d):5:6 with yerrorbars pt 7 ps 1.2 lc rgb "#b2182b" title "mean +- standard error"
unset multiplot
