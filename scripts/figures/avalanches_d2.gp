# ln(<s> + 1) against (D/d)^2 (docs/GEOMETRY.md, "Clogging: against published 2D silos"): the
# clogging study's mean avalanche per opening, with the tangential spring (cases) and with the
# viscous law (viscous, the earlier study), the error bar the standard error propagated,
# se / (<s> + 1). Inputs as scripts/figures/avalanches.gp's cases files (scripts/avalanches.py).
#   gnuplot -e "cases='docs/figures/data/avalanches/avalanches_cases.tsv'; viscous='docs/figures/data/avalanches_viscous/avalanches_cases.tsv'; out='docs/figures/avalanches_d2.png'" scripts/figures/avalanches_d2.gp
if (!exists("cases")) cases = "docs/figures/data/avalanches/avalanches_cases.tsv"
if (!exists("viscous")) viscous = "docs/figures/data/avalanches_viscous/avalanches_cases.tsv"
if (!exists("out")) out = "docs/figures/avalanches_d2.png"
if (!exists("d")) d = 0.002
# The fitted growth laws (scripts/avalanches.py's avalanches_growth.gp beside the cases file).
if (!exists("growth")) growth = "docs/figures/data/avalanches/avalanches_growth.gp"
load growth
set datafile separator "\t"
set datafile columnheaders
set terminal pngcairo size 760,560 font "DejaVu Sans,12"
set output out
set title "Mean avalanche size against the opening squared"
set xlabel "(D/d)^2"
set ylabel "ln(<s> + 1)"
set grid
set key top left opaque box
set samples 400
plot cases using (($2/d)**2):(log($5+1)):($6/($5+1)) with yerrorbars pt 7 ps 1.2 lc rgb "#b2182b" title "spring (contact.tangential = \"spring\", gamma_s 40)", \
     [5:20] exp_a + exp_b * x with lines dt 2 lc rgb "#b2182b" title sprintf("ln(<s>+1) = %.2f + %.3f (D/d)^2", exp_a, exp_b), \
     [5:(crit_Dc**2 - 0.3)] log(crit_A * (crit_Dc - sqrt(x))**(-crit_g) + 1) with lines dt 4 lc rgb "#444444" title sprintf("<s> = %.3g (%.2f - D/d)^{-%.2f}", crit_A, crit_Dc, crit_g), \
     viscous using (($2/d)**2):(log($5+1)):($6/($5+1)) with yerrorbars pt 5 ps 1.0 lc rgb "#2166ac" title "viscous (gamma_s 150, the earlier study)"
