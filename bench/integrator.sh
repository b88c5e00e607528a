#!/usr/bin/env bash
# Issue 18: the cost of numerics.integrator on the fixed states A and B (bench_throughput, one
# thread pinned to CPU 1): this build's default (verlet), this build with symplectic_euler, and a
# base build's default (the "what a scene turns off costs nothing" check), alternating within each
# of REPEATS rounds (default 9), STEPS timed steps (default 5000) after the 500-step warm-up.
# Printed: every run's ns per grain-step, wall clock and CPU time (ns x cpu_seconds / seconds: the
# CPU time leaves out the other processes' turns on a shared machine), then per state and variant
# the median, min and max of each, and the medians' ratios to this build's Verlet.
#   bash bench/integrator.sh BASE_BUILD_DIR [REPEATS] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:?usage: bench/integrator.sh BASE_BUILD_DIR [REPEATS] [STEPS]}
reps=${2:-9}
steps=${3:-5000}
echo "date $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git rev-parse --short HEAD), base $base, load $(cut -d' ' -f1-3 /proc/loadavg)"
# "wall/cpu" ns per grain-step of one bench_throughput line
ns() { "$@" | python3 -c "import re,sys; f=dict(re.findall(r'(\w+) ([0-9.eE+-]+)', sys.stdin.read())); w=float(f['ns_per_grain_step']); print(f'{w:.3f}/{w*float(f[\"cpu_seconds\"])/float(f[\"seconds\"]):.3f}')"; }
for s in A B; do
    b=() v=() e=()
    for ((r = 0; r < reps; r++)); do
        b+=("$(ns taskset -c 1 "$base/bench_throughput" "bench/bench_$s.toml" --steps "$steps")")
        v+=("$(ns taskset -c 1 ./build/bench_throughput "bench/bench_$s.toml" --steps "$steps")")
        e+=("$(ns taskset -c 1 ./build/bench_throughput "bench/bench_$s.toml" --steps "$steps" \
            --set numerics.integrator=symplectic_euler)")
    done
    python3 - "$s" "${b[*]}" "${v[*]}" "${e[*]}" <<'PY'
import statistics, sys
s = sys.argv[1]
rows = {"base verlet": sys.argv[2], "verlet": sys.argv[3], "symplectic_euler": sys.argv[4]}
for i, clock in enumerate(("wall", "cpu")):
    med = {}
    for k, txt in rows.items():
        xs = [float(x.split("/")[i]) for x in txt.split()]
        med[k] = statistics.median(xs)
        print(f"{s} {clock} {k:17s} runs {' '.join(f'{x:.2f}' for x in xs)}")
        print(f"{s} {clock} {k:17s} median {med[k]:.2f} ns/grain-step  min {min(xs):.2f}  max {max(xs):.2f}")
    for k in ("base verlet", "symplectic_euler"):
        print(f"{s} {clock} {k} / verlet (medians): {med[k] / med['verlet']:.3f}")
PY
done
