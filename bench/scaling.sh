#!/usr/bin/env bash
# Issue 18: cost as the scene grows. Wide pre-filled silos of N = 1e3 ... 1e6 grains (the paper's
# scene, examples/paper_24d.toml, with a channel W = sqrt(N) d wide, closed (no opening), no
# inflow, a triangular lattice fill of N grains touching (fill.gap = 0) from the floor, at rest;
# dt = 5e-5 tau, the scene's), run by bench_throughput: ns per grain-step on one thread (pinned to
# CPU 1) and on two (CPUs 0 and 1), the process's peak resident memory, the fill's time and the
# first neighbour-list build's (the first compute_forces) and a forced rebuild's (with its forces). REPEATS rounds (default 3), each
# alternating one thread and two; STEPS = max(MIN_STEPS, 2e7 / N) timed steps (few hundred at 1e6)
# after a warm-up of a tenth of them. Writes bench/scaling/scaling.dat (one line per run) and
# bench/scaling/summary.dat (medians per N and threads), and draws bench/scaling/scaling.png with
# bench/scaling/scaling.gp. The machine is shared: the load is printed; CPU time is given beside
# the wall time for one thread (the other processes' turns are not in it).
#   bash bench/scaling.sh [REPEATS] [MIN_STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-3}
min_steps=${2:-300}
out=bench/scaling
mkdir -p "$out"
echo "# date $(date -u '+%Y-%m-%d %H:%M UTC'), commit $(git rev-parse --short HEAD), load $(cut -d' ' -f1-3 /proc/loadavg)" >"$out/scaling.dat.part"
echo "# N W_d threads steps ns_per_grain_step_wall cpu_seconds seconds max_rss_kib fill_s first_forces_s listed_pairs list_builds rebuild_s" >>"$out/scaling.dat.part"
for n in 1000 3000 10000 30000 100000 300000 1000000; do
    w=$(python3 -c "import math; print(round(math.sqrt($n)))")
    rows=$(( (n + w - 1) / w ))
    len=$(( rows + 20 ))  # rows are 0.87 d apart: room above the fill for the 4 d inflow band
    steps=$(( 20000000 / n )); (( steps < min_steps )) && steps=$min_steps
    warm=$(( steps / 10 ))
    sets=(--set "channel.width={reduced=$w}" --set "channel.length={reduced=$len}" --set channel.opening=0
          --set inflow.rate=0 --set fill.kind=lattice --set fill.count=$n --set fill.gap=0)
    for ((r = 0; r < reps; r++)); do
        for t in 1 2; do
            cpus=1; [[ $t == 2 ]] && cpus=0,1
            line=$(taskset -c "$cpus" ./build/bench_throughput examples/paper_24d.toml --steps "$steps" \
                --warmup "$warm" --threads "$t" "${sets[@]}")
            echo "$line" >&2
            python3 - "$n" "$w" "$t" "$line" >>"$out/scaling.dat.part" <<'PY'
import re, sys
n, w, t, line = sys.argv[1:5]
f = dict(re.findall(r"(\w+) ([0-9.eE+-]+)", line))
print(n, w, t, f["steps"], f["ns_per_grain_step"], f["cpu_seconds"], f["seconds"], f["max_rss_kib"],
      f["fill_seconds"], f["first_forces_seconds"], f["listed_pairs"], f["list_builds"], f["rebuild_seconds"])
PY
        done
    done
done
mv "$out/scaling.dat.part" "$out/scaling.dat"
python3 - "$out" <<'PY'
import statistics, sys, collections
out = sys.argv[1]
runs = collections.defaultdict(list)
for line in open(f"{out}/scaling.dat"):
    if line.startswith("#"): continue
    n, w, t, steps, ns, cpu, sec, rss, fill, first, pairs, builds, rebuild = line.split()
    runs[(int(n), int(t))].append((float(ns), float(cpu) / float(sec) * float(ns), int(rss), float(fill), float(first), int(pairs), float(rebuild)))
with open(f"{out}/summary.dat.part", "w") as o:
    o.write("# N threads ns_wall_median ns_wall_min ns_wall_max ns_cpu_median(1 thread) max_rss_kib_median bytes_per_grain fill_s first_forces_s pairs_per_grain rebuild_ns_per_grain\n")
    for (n, t), v in sorted(runs.items()):
        ns = [x[0] for x in v]
        cpu = statistics.median(x[1] for x in v) if t == 1 else float("nan")
        rss = statistics.median(x[2] for x in v)
        o.write(f"{n} {t} {statistics.median(ns):.2f} {min(ns):.2f} {max(ns):.2f} {cpu:.2f} {rss:.0f} {rss * 1024 / n:.0f} "
                f"{statistics.median(x[3] for x in v):.4f} {statistics.median(x[4] for x in v):.4f} {v[0][5] / n:.3f} "
                f"{statistics.median(x[6] for x in v) * 1e9 / n:.1f}\n")
import os
os.replace(f"{out}/summary.dat.part", f"{out}/summary.dat")
print(open(f"{out}/summary.dat").read())
PY
gnuplot "$out/scaling.gp"
