# Error against cost from `granflow accuracy` (docs/ACCURACY.md). Called by the command itself
# when gnuplot is installed, or by hand:
#   gnuplot -e "csv='out/accuracy/accuracy.csv'; png='out/accuracy/accuracy.png'" scripts/plot_accuracy.gp
# Left: error of each quantity against the finest step versus CPU seconds per simulated second of
# the scene (time-step rows that ran). Right: the same errors versus dt / tau, with the steps that
# the guard refused (restitution and gas only), and the seed-to-seed standard errors of the outflow
# and the contacts for scale. Points with zero error (the reference itself) do not appear on log axes.
if (!exists("csv")) csv = "out/accuracy/accuracy.csv"
if (!exists("png")) png = "out/accuracy/accuracy.png"

set terminal pngcairo size 1200,480 font "DejaVu Sans,10"
set output png
set datafile separator ","
set datafile missing "nan"
set logscale xy
set grid
set yrange [1e-6:1]
set key top left box opaque
set format y "10^{%L}"

isdt(x) = strcol("study") eq "dt" ? x : NaN
pos(y) = y > 0 ? y : NaN

set multiplot layout 1,2 title "granflow accuracy: error against the finest time step"

set xlabel "CPU seconds per simulated second (scene runs, one core)"
set ylabel "error against the finest step"
plot csv using (isdt(column("cpu_s_per_sim_s"))):(pos(column("err_restitution"))) with linespoints lw 2 pt 7 title "restitution at 1 m/s (absolute)", \
     ''  using (isdt(column("cpu_s_per_sim_s"))):(pos(column("err_gas"))) with linespoints lw 2 pt 5 title "undamped gas energy (relative)", \
     ''  using (isdt(column("cpu_s_per_sim_s"))):(pos(column("err_outflow"))) with linespoints lw 2 pt 9 title "mean outflow (relative)", \
     ''  using (isdt(column("cpu_s_per_sim_s"))):(pos(column("err_contacts"))) with linespoints lw 2 pt 11 title "mean window contacts (relative)"

set xlabel "dt / tau"
set format x "10^{%L}"
set key top left
plot csv using (isdt(column("dt_tau"))):(pos(column("err_restitution"))) with linespoints lw 2 pt 7 title "restitution at 1 m/s", \
     ''  using (isdt(column("dt_tau"))):(pos(column("err_gas"))) with linespoints lw 2 pt 5 title "undamped gas energy", \
     ''  using (isdt(column("dt_tau"))):(pos(column("err_outflow"))) with linespoints lw 2 pt 9 title "mean outflow", \
     ''  using (isdt(column("dt_tau"))):(pos(column("err_contacts"))) with linespoints lw 2 pt 11 title "mean window contacts", \
     ''  using (isdt(column("dt_tau"))):(pos(column("outflow_sd")/column("outflow_mean")/sqrt(column("seeds")))) with lines dt 2 lc rgb "gray40" title "outflow: seed standard error", \
     ''  using (isdt(column("dt_tau"))):(pos(column("contacts_sd")/column("contacts_mean")/sqrt(column("seeds")))) with lines dt 3 lc rgb "gray60" title "contacts: seed standard error"

unset multiplot
