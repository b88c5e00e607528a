#!/usr/bin/env bash
# Pictures of a whole trajectory, per frame: `granflow render FILES --frames` (one PNG per frame)
# and `--movie` against ParaView drawing the same grains as discs (`pvbatch` of Debian's paraview
# under xvfb-run: bench/paraview/discs.py, the Point Gaussian representation's "Plain circle",
# one PNG per frame), on the 10,000-grain 2D trajectory bench/lammps/in.traj10k writes (dump
# custom, FRAMES frames), all at SIZE x SIZE pixels. Alternating in each round, medians over the
# rounds of the wall time and the CPU time (user + sys of the process tree, which a loaded machine
# inflates less) per frame, the whole command each (start, reading, drawing, PNG writing or
# encoding). granflow draws flat discs in the contact colour mode (its contacts computed from the
# geometry); ParaView flat discs coloured by the radius (it computes no contacts). Each round also
# runs the three on the first frame alone, so that the cost of one more frame of a long trajectory
# (each program's start taken out) is printed beside the whole command's cost per frame.
# Needs lmp (Debian's lammps), pvbatch (paraview, python3-paraview) and xvfb-run (xvfb).
# Usage: bench/trajectory_vs_paraview.sh [ROUNDS=3] [FRAMES=10] [SIZE=1280]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
frames=${2:-10}
size=${3:-1280}
export OMP_NUM_THREADS=1
for c in lmp pvbatch xvfb-run; do
    command -v $c >/dev/null || { echo "trajectory_vs_paraview.sh: $c not found" >&2; exit 2; }
done
gf=$PWD/build/granflow
here=$PWD/bench
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
lmp -in "$here/lammps/in.traj10k" -var frames "$frames" -log none -screen none
files=$(ls dump.*.lammpstrj | sort -t. -k2 -n | tr '\n' ' ')
echo "== trajectory pictures, granflow vs ParaView pvbatch, $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git -C "$here" describe --always --dirty --abbrev=12)"
echo "paraview: $(pvbatch --version 2>/dev/null | head -n 1); $frames frames of 10000 grains, ${size}x${size}; load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)"
timed() {  # timed NAME CMD...: "NAME wall cpu" (seconds, /usr/bin/time: children included)
    local name=$1
    shift
    /usr/bin/time -f "%e %U %S" -o t.txt "$@" >/dev/null 2>&1
    read -r w u s <t.txt
    echo "$name $w $(echo "$u + $s" | bc -l)"
}
first=${files%% *}
for ((r = 1; r <= rounds; r++)); do
    rm -rf pv fr m.mp4 && mkdir pv
    timed granflow_frames "$gf" render $files --frames fr --width "$size" --height "$size" >>rows.txt
    timed granflow_movie "$gf" render $files --movie m.mp4 --width "$size" --height "$size" >>rows.txt
    # shellcheck disable=SC2086
    timed paraview_pvbatch xvfb-run -a pvbatch "$here/paraview/discs.py" pv "$size" $files >>rows.txt
    [ "$(ls pv | wc -l)" -eq "$frames" ] || { echo "ParaView wrote $(ls pv | wc -l) images" >&2; exit 1; }
    tail -n 3 rows.txt | sed "s/^/round $r: /"
    # The same three on the first frame alone: each program's start, reading and one frame.
    rm -rf pv fr m.mp4 && mkdir pv
    timed granflow_frames "$gf" render "$first" --frames fr --width "$size" --height "$size" >>one.txt
    timed granflow_movie "$gf" render "$first" --movie m.mp4 --width "$size" --height "$size" >>one.txt
    timed paraview_pvbatch xvfb-run -a pvbatch "$here/paraview/discs.py" pv "$size" "$first" >>one.txt
    tail -n 3 one.txt | sed "s/^/round $r, first frame alone: /"
done
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "medians per frame (s): wall, cpu"
for name in granflow_frames granflow_movie paraview_pvbatch; do
    w=$(awk -v n="$name" -v f="$frames" '$1 == n {print $2 / f}' rows.txt | sort -g |
        awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}')
    c=$(awk -v n="$name" -v f="$frames" '$1 == n {print $3 / f}' rows.txt | sort -g |
        awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}')
    echo "$name $w $c"
done | tee med.txt
awk '{w[$1] = $2; c[$1] = $3} END {
    printf "ParaView / granflow frames: wall %.1fx, cpu %.1fx\n", w["paraview_pvbatch"] / w["granflow_frames"], c["paraview_pvbatch"] / c["granflow_frames"];
    printf "ParaView / granflow movie: wall %.1fx, cpu %.1fx\n", w["paraview_pvbatch"] / w["granflow_movie"], c["paraview_pvbatch"] / c["granflow_movie"]}' med.txt
# Per frame of a long trajectory: each round's (whole trajectory - first frame alone) / (FRAMES - 1),
# the start and the first frame taken out; medians over the rounds.
if ((frames > 1)); then
    echo "per extra frame, (FRAMES frames - the first alone) / (FRAMES - 1), medians (s): wall, cpu"
    for name in granflow_frames granflow_movie paraview_pvbatch; do
        paste <(awk -v n="$name" '$1 == n' rows.txt) <(awk -v n="$name" '$1 == n' one.txt) |
            awk -v f="$frames" '{print ($2 - $5) / (f - 1), ($3 - $6) / (f - 1)}' >d.txt
        w=$(cut -d' ' -f1 d.txt | sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}')
        c=$(cut -d' ' -f2 d.txt | sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}')
        echo "$name $w $c"
    done | tee extra.txt
    awk '{w[$1] = $2; c[$1] = $3} END {
        printf "per extra frame, ParaView / granflow frames: wall %.1fx, cpu %.1fx\n", w["paraview_pvbatch"] / w["granflow_frames"], c["paraview_pvbatch"] / c["granflow_frames"];
        printf "per extra frame, ParaView / granflow movie: wall %.1fx, cpu %.1fx\n", w["paraview_pvbatch"] / w["granflow_movie"], c["paraview_pvbatch"] / c["granflow_movie"]}' extra.txt
fi
