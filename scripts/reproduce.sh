#!/usr/bin/env bash
# Regenerates a study from scratch: its sweeps, its figures (docs/figures/) and its numbers.
#   bash scripts/reproduce.sh [OUT]                  the paper (below), as before
#   bash scripts/reproduce.sh TARGET [OUT]           TARGET one of
#     paper         the reproduction of Hu et al. 2004: the width sweep, the ensembles near the
#                   transition, the two modelling variants, the onset run with its Figure 5
#                   snapshot and movie, the figures and the table of docs/REPRODUCTION.md
#     beverloo      the silo over its opening (examples/beverloo_sweep.toml, 52 runs) and the 2D
#                   Beverloo fit: docs/figures/beverloo.png, beverloo_numbers.md (docs/GEOMETRY.md);
#                   the sweep took 23 min of wall time (650 s of CPU) on this project's 2-core
#                   machine while two builds ran beside it
#     hopper_angle  the hopper over its angle (examples/hopper_angle_sweep.toml, 18 runs):
#                   hopper_angle.png, hopper_angles.png, hopper_angle_numbers.md (docs/GEOMETRY.md);
#                   the sweep took 5 min of wall time (150 s of CPU) on the same machine, loaded
#     clogging      the clogging silo over its opening (examples/clogging_sweep.toml, 16 runs of 25 s),
#                   with and without the obstacle (obstacle_sweep.toml, 4): avalanches.png, avalanches_d2.png and the
#                   avalanche tables
#                   (docs/GEOMETRY.md, "Clogging: avalanche sizes")
#     phase         the width x opening phase diagram (examples/phase_diagram.toml, 300 runs, and
#                   its D = 9 and 10 d rows): phase_diagram.png and its tables (docs/PHASE.md)
#     gap           Figure 4a with contacts counted within 0.02 d: the dense run (28 d, seed 1)
#                   and the paper's widths at gap 0 and 0.02 d (6 runs of 5 s at the paper's dt):
#                   fig4a_gap.png (docs/REPRODUCTION.md)
# (default OUT = out/reproduction). Sweeps continue where they stopped when the command is given
# again. Wall time on a 2-core machine: see docs/REPRODUCTION.md and docs/GEOMETRY.md (each
# sweep's time is printed).
set -euo pipefail
cd "$(dirname "$0")/.."
target=paper
case ${1:-} in paper | beverloo | hopper_angle | clogging | phase | gap) target=$1; shift ;; esac
out=${1:-out/reproduction}
bash scripts/setup.sh
bash scripts/build.sh
mkdir -p "$out"
start=$(date +%s)

# The clogging studies (docs/GEOMETRY.md): two sweeps, then scripts/avalanches.py.
if [[ $target == clogging ]]; then
    for sweep in clogging_sweep obstacle_sweep; do
        ./build/granflow sweep "examples/$sweep.toml" --out "$out/$sweep" --jobs 2
    done
    /usr/bin/python3 scripts/avalanches.py d=0.002 docs/figures/data/avalanches "$out/clogging_sweep"
    /usr/bin/python3 scripts/avalanches.py docs/figures/data/avalanches_obstacle "$out/obstacle_sweep"
    gnuplot -e "ccdf='docs/figures/data/avalanches/avalanches_ccdf.tsv'; cases='docs/figures/data/avalanches/avalanches_cases.tsv'; out='docs/figures/avalanches.png'" scripts/figures/avalanches.gp
    gnuplot scripts/figures/avalanches_d2.gp
    echo "reproduce: done in $(( $(date +%s) - start )) s"
    exit 0
fi
# The phase diagram (docs/PHASE.md): the 5 x 5 grid and two more openings, then its fit.
if [[ $target == phase ]]; then
    ./build/granflow sweep examples/phase_diagram.toml --out "$out/phase" --jobs 2
    sed 's/^values = \[{ reduced = 7.5 }.*/values = [{ reduced = 9 }, { reduced = 10 }]/; s|^scene = .*|scene = "'"$PWD"'/examples/paper_24d.toml"|' \
        examples/phase_diagram.toml >"$out/phase_rows.toml"
    ./build/granflow sweep "$out/phase_rows.toml" --out "$out/phase_rows" --jobs 2
    /usr/bin/python3 scripts/phase_diagram.py docs/figures/data "$out/phase" "$out/phase_rows"
    gnuplot -e "points='docs/figures/data/phase_points.csv'; wc='docs/figures/data/phase_wc.csv'; out='docs/figures/phase_diagram.png'" scripts/figures/phase.gp
    echo "reproduce: done in $(( $(date +%s) - start )) s"
    exit 0
fi
# Figure 4a with a contact gap (docs/REPRODUCTION.md).
if [[ $target == gap ]]; then
    common=(--force --until 5.0 --set output.mean_from=3.5 --set movie.enabled=false --set 'snapshots.times=[]'
            --set dump.enabled=false --set onset.snapshot=false --set onset.movie=false)
    for w in 28 23.5 24; do
        for g in 0 0.02; do
            ./build/granflow run examples/paper_24d.toml --out "$out/gap/w${w}_g$g" "${common[@]}" \
                --set "channel.width={ reduced = $w }" --set "window.contact_gap={ reduced = $g }"
        done
    done
    /usr/bin/python3 scripts/fig4a_gap.py "$out/gap/w28_g0.02" docs/figures/data docs/figures/fig4a_gap.png \
        "23.5 d, gap 0.02 d=$out/gap/w23.5_g0.02" "24 d, gap 0.02 d=$out/gap/w24_g0.02"
    /usr/bin/python3 scripts/fig4a_gap.py "$out/gap/w28_g0" "$out/gap/fig0" "$out/gap/fig4a_gap0.png" \
        "23.5 d=$out/gap/w23.5_g0" "24 d=$out/gap/w24_g0"
    echo "reproduce: done in $(( $(date +%s) - start )) s"
    exit 0
fi
# The discharge studies (docs/GEOMETRY.md): one sweep each, then scripts/discharge_fit.py. Two
# runs at a time: the machine these were measured on has 2 cores.
if [[ $target != paper ]]; then
    sweep=${target}_sweep
    ./build/granflow sweep "examples/$sweep.toml" --out "$out/$sweep" --jobs 2
    echo "reproduce: $sweep took $(( $(date +%s) - start )) s (wall, $(nproc) cores)"
    /usr/bin/python3 scripts/discharge_fit.py "$target" "$out/$sweep" docs/figures
    echo "reproduce: done in $(( $(date +%s) - start )) s; figures and ${target}_numbers.md in docs/figures"
    exit 0
fi
for sweep in paper_sweep paper_ensemble paper_sweep_wall_gamma paper_sweep_reading_a; do
    t0=$(date +%s)
    ./build/granflow sweep "examples/$sweep.toml" --out "$out/$sweep"
    echo "reproduce: $sweep took $(( $(date +%s) - t0 )) s (wall, $(nproc) cores)"
done
# The onset run: the first width and seed of the ensembles whose run turned dense, with pictures.
onset=$(python3 - "$out/paper_ensemble/sweep.csv" <<'PY'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["onset_time"] != "none"]
rows.sort(key=lambda r: (float(r["channel.width_si"]), int(r["seed"])))
print(f'{rows[0]["channel.width"]};{rows[0]["seed"]};{float(rows[0]["onset_time"]) + 1.2:.2f}' if rows else "")
PY
)
if [[ -n $onset ]]; then
    IFS=';' read -r width seed until <<<"$onset"
    ./build/granflow run examples/paper_24d.toml --out "$out/onset" --force --until "$until" \
        --set "channel.width=$width" --set "run.seed=$seed" --set movie.enabled=false \
        --set 'snapshots.times=[]' --set dump.enabled=false
fi
# The figures and the table: figures.py reads the logs, fits Fig. 4a's line, writes the plotted data
# (docs/figures/data/*.tsv) and numbers.md, and draws each figure with scripts/figures/fig<N>.gp.
python3 scripts/figures.py "$out" docs/figures
# Splice the generated table into the report.
python3 - docs/REPRODUCTION.md docs/figures/numbers.md <<'PY'
import sys
report, numbers = sys.argv[1], open(sys.argv[2]).read()
text = open(report).read()
a, b = "<!-- numbers: generated by scripts/reproduce.sh -->", "<!-- /numbers -->"
i, j = text.index(a) + len(a), text.index(b)
open(report, "w").write(text[:i] + "\n" + numbers + text[j:])
PY
echo "reproduce: done in $(( $(date +%s) - start )) s; figures in docs/figures, table in docs/REPRODUCTION.md"
