# Figure 5 of Hu et al. 2004: the region above the opening at the onset of the dense state, grains
# in contact black. The picture is not drawn here: it is onset_snapshot.png, which the onset run
# of scripts/reproduce.sh (granflow run, [onset] in docs/SCENE.md) draws itself at its detected
# onset, with its own overlay (time, width, grains in the channel, outflow, window contact
# number) and the observation window dashed. This script only frames it, pixel for pixel (one
# image pixel on one output pixel), under a caption naming the run and the onset time.
# Inputs:
#   img   the onset run's onset_snapshot.png
#   data  written by scripts/figures.py (tab-separated, one header line): columns image_width_px,
#         image_height_px (of img), channel_width_d, seed, onset_time_s (of the run, its summary.json)
#   out   the PNG to write
# Drawn by scripts/figures.py; by hand, from the repository root (OUT: the folder given to
# scripts/reproduce.sh):
#   gnuplot -e "img='OUT/onset/onset_snapshot.png'; data='docs/figures/data/fig5.tsv'; out='docs/figures/fig5.png'" scripts/figures/fig5.gp
if (!exists("img")) { exit error "fig5.gp: give img='OUT/onset/onset_snapshot.png' (see the header)" }
if (!exists("data")) data = "docs/figures/data/fig5.tsv"
if (!exists("out")) out = "docs/figures/fig5.png"

set datafile separator "\t"
set datafile columnheaders
stats data using "image_width_px" nooutput
w_px = int(STATS_min)
stats data using "image_height_px" nooutput
h_px = int(STATS_min)
stats data using "channel_width_d" nooutput
width_d = STATS_min
stats data using "seed" nooutput
seed = int(STATS_min)
stats data using "onset_time_s" nooutput
t_on = STATS_min

caption_px = 56
# The plot area is the image and a one-pixel margin round it, so that each image pixel lands on
# one output pixel (checked: pngcairo in gnuplot 5.4 then reproduces every pixel of the image).
out_w = w_px + 2
out_h = h_px + 2 + caption_px
set terminal pngcairo size out_w, out_h font "DejaVu Sans,12" background "white"
set output out
set lmargin at screen 0
set rmargin at screen 1
set bmargin at screen 0
set tmargin at screen real(h_px + 2) / out_h
set xrange [-1 : w_px]
set yrange [-1 : h_px]
unset border
unset tics
unset key
set label 1 sprintf("Fig. 5: the onset run (channel width %g d, seed %d) at its detected onset, t = %.2f s", width_d, seed, t_on) \
    at screen 0.5, screen 1 - 20.0 / out_h center
set label 2 "onset\\_snapshot.png as drawn by granflow run; grains in contact black, observation window dashed" \
    at screen 0.5, screen 1 - 42.0 / out_h center font "DejaVu Sans,10"
plot img binary filetype=png with rgbimage
