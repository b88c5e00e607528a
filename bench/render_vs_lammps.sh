#!/usr/bin/env bash
# granflow's picture of a state against LAMMPS's `dump image` of the same state at the same size
# (issue 18), side by side in one script: both pinned to the same CPU (the last one), alternating in
# each round, medians over the rounds.
#
# Two states: bench/states/A.csv (2397 grains in the 24 d channel) and render_bench's synthetic
# frame of 3000 grains (written as a state by render_bench --save-state), each at 1280x720.
#  - granflow: build/render_bench FRAMES contact ... : the median over the frames of render()
#    (draw with OSMesa/llvmpipe + glReadPixels + RGBA->RGB, into a reused Image, as the run's
#    picture worker draws), of write_png() (libpng, zlib, the file written), and the MP4 encoder's
#    cost per frame (Mp4Sink frame() of all frames + end(), over the frames: swscale and x264
#    at PRESET, whose threads share the pinned CPU). "still" = render + png; "movie" = render
#    + mp4.
#  - LAMMPS: bench/lammps/in.dump_image: the atoms read, nothing computed, a PNG `dump image`
#    (type colour, each atom its diameter) every step of FRAMES - 1 steps (FRAMES images, step 0
#    included): its timing breakdown's Output row over the images. zoom 2.0 (A) and 1.9 (3000)
#    make the box about fill the height as granflow's camera (the domain + 5%) does; LAMMPS draws
#    shaded spheres and the box, granflow flat discs, walls, the window and the overlay text.
# Prints each round, then per state the medians and the ratio LAMMPS / granflow.
# BASE (optional): another render_bench binary (an earlier build, copied aside), run in each round
# right after build/render_bench on the same state, pinned alike: its rows are printed as "base"
# beside granflow's, a before/after in the same run.
#
# Usage: bench/render_vs_lammps.sh [ROUNDS=5] [FRAMES=20] [PRESET=ultrafast] [BASE]   (PRESET: the
# x264 preset of the movie column; ultrafast is movie.preset's default since issue 18)
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}
frames=${2:-20}
preset=${3:-ultrafast}
base=${4:-}
cpu=$(($(nproc) - 1))
export OMP_NUM_THREADS=1
command -v lmp >/dev/null || { echo "render_vs_lammps.sh: lmp (Debian's lammps) not found" >&2; exit 2; }
[ -x build/render_bench ] || { echo "render_vs_lammps.sh: build/render_bench missing (bash scripts/build.sh)" >&2; exit 2; }
[ -z "$base" ] || [ -x "$base" ] || { echo "render_vs_lammps.sh: BASE $base is not an executable" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 bench/lammps/state_to_data.py bench/states/A.csv "$tmp/A.data" >/dev/null
build/render_bench 1 contact medium "$tmp/x.mp4" --save-state "$tmp/S3000.csv" --render-only >/dev/null
python3 bench/lammps/state_to_data.py "$tmp/S3000.csv" "$tmp/S3000.data" --xlo -0.001 --xhi 0.086 \
    --ylo -0.002 --yhi 0.14 >/dev/null
mkdir -p "$tmp/img"
echo "== granflow picture vs LAMMPS dump image, $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git describe --always --dirty --abbrev=12)"
echo "lammps: $(lmp -h 2>/dev/null | grep -m1 'Simulator - ' | sed 's/.*Simulator - //'), 1 MPI task, OMP_NUM_THREADS=1"
echo "runs: $rounds rounds x {A (2397 grains), S3000 (3000 grains)} x {granflow${base:+, base}, LAMMPS}, $frames frames each, 1280x720, pinned to CPU $cpu"
[ -z "$base" ] || echo "base: $base"
echo "load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((r = 1; r <= rounds; r++)); do
    for s in A S3000; do
        state=()
        zoom=1.9
        if [ "$s" = A ]; then state=(--state bench/states/A.csv); zoom=2.0; fi
        taskset -c "$cpu" build/render_bench "$frames" contact "$preset" "$tmp/gf.mp4" "${state[@]}" >"$tmp/gf_${s}_$r.txt"
        if [ -n "$base" ]; then
            taskset -c "$cpu" "$base" "$frames" contact "$preset" "$tmp/gf.mp4" "${state[@]}" >"$tmp/base_${s}_$r.txt"
        fi
        rm -f "$tmp"/img/*
        taskset -c "$cpu" lmp -in bench/lammps/in.dump_image -var data "$tmp/$s.data" -var out "$tmp/img" \
            -var steps $((frames - 1)) -var zoom "$zoom" -log "$tmp/lmp_${s}_$r.log" -screen none -nocite >/dev/null
        n=$(ls "$tmp/img" | wc -l)
        [ "$n" -eq "$frames" ] || { echo "LAMMPS wrote $n images, expected $frames" >&2; exit 1; }
    done
    echo "round $r/$rounds done ($(cut -d' ' -f1 /proc/loadavg))" >&2
done
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$tmp" "$rounds" "$frames" "${base:+1}" <<'PY'
import re, statistics, sys
tmp, rounds, frames, has_base = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4] == "1"
med = statistics.median

def granflow(path):
    t = open(path).read()
    num = lambda pat: float(re.search(pat, t).group(1))
    return {"render": num(r"render \(draw \+ readback\): [0-9.]+ ms/frame \(median ([0-9.]+)\)"),
            "png": num(r"png write \(libpng, zlib\): [0-9.]+ ms/frame \(median ([0-9.]+)\)"),
            "mp4": num(r"mp4 encode \(x264 preset \w+, crf \d+\): ([0-9.]+) ms/frame"),
            "grains": int(re.search(r"grains (\d+)", t).group(1))}

def lammps(path):
    t = open(path).read()
    out = re.search(r"^Output\s*\|\s*([0-9.eE+-]+)\s*\|\s*([0-9.eE+-]+)", t, re.M)
    loop = re.search(r"Loop time of ([0-9.eE+-]+)", t)
    if not out or not loop:
        sys.exit(f"cannot read LAMMPS's timing in {path}")
    return {"output": 1e3 * float(out.group(2)) / frames, "loop": 1e3 * float(loop.group(1)) / frames}

for s in ["A", "S3000"]:
    l = [lammps(f"{tmp}/lmp_{s}_{r}.log") for r in range(1, rounds + 1)]
    lo = [x["output"] for x in l]
    f = lambda v: " ".join(f"{x:.1f}" for x in v)
    for who in ["granflow", "base"] if has_base else ["granflow"]:
        g = [granflow(f"{tmp}/{'gf' if who == 'granflow' else 'base'}_{s}_{r}.txt") for r in range(1, rounds + 1)]
        still = [x["render"] + x["png"] for x in g]
        movie = [x["render"] + x["mp4"] for x in g]
        if who == "granflow":
            print(f"{s} ({g[0]['grains']} grains), ms per 1280x720 picture, per round:")
        print(f"  {who} render (draw + readback) {f([x['render'] for x in g])}; png {f([x['png'] for x in g])}; "
              f"mp4 frame {f([x['mp4'] for x in g])}")
        print(f"  {who} still (render + png) {f(still)}; movie frame (render + mp4) {f(movie)}")
        print(f"  {who} medians: render {med(x['render'] for x in g):.1f}, png {med(x['png'] for x in g):.1f}, "
              f"mp4 frame {med(x['mp4'] for x in g):.1f}, still {med(still):.1f}, movie frame {med(movie):.1f}; "
              f"ratio LAMMPS / {who}: still {med(lo) / med(still):.2f}, movie frame {med(lo) / med(movie):.2f}, "
              f"render alone {med(lo) / med(x['render'] for x in g):.2f}")
    print(f"  LAMMPS dump image (Output row / images) {f(lo)}; loop / images {f([x['loop'] for x in l])}; "
          f"median {med(lo):.1f}")
PY
