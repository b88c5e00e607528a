#!/usr/bin/env bash
# `granflow run` against bench_throughput on the same steps: what the run layer (sources, the
# clog detector, the samples and logs, the checkpoint at the end) adds to the engine's cost per
# grain-step. On bench states A and B, one thread, double and mixed+fma, REPEATS rounds, the two
# programs alternating (the order swapped every round) so that both see the same load. The run
# goes to time.until = UNTIL (no pictures, no dumps); bench_throughput then times as many steps
# with no warm-up, as the run does. Per case, medians of: wall ns per grain-step (the run's
# summary.json grain_steps_per_second, bench_throughput's ns_per_grain_step) and CPU ns per
# grain-step (summary.json cpu_seconds, bench_throughput's cpu_seconds, over grain-steps), and
# the ratios run / bench.
# Usage: bench/run_vs_throughput.sh [REPEATS] [UNTIL_A] [UNTIL_B] [BUILD_DIR]   (5, 0.04, 0.4, build)
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-5} until_a=${2:-0.04} until_b=${3:-0.4} build=$(realpath "${4:-build}")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
declare -A choice=([double]="" [mixed+fma]="--set numerics.precision=\"mixed\" --set numerics.fma=true")
echo "== granflow run vs bench_throughput, $(git describe --always --dirty --abbrev=12), $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)"
cd bench
for r in $(seq "$reps"); do
    for st in A B; do
        until=$until_a
        [[ $st == B ]] && until=$until_b
        for c in double mixed+fma; do
            # shellcheck disable=SC2086 # the choice's --set pairs split on purpose
            run() {
                "$build/granflow" run "bench_$st.toml" --out "$tmp/run_$st$c" --force --threads 1 \
                    --until "$until" --set movie.enabled=false --set 'snapshots.times=[]' \
                    --set dump.enabled=false ${choice[$c]} >/dev/null 2>&1
                /usr/bin/python3 -c 'import json, sys
j = json.load(open(sys.argv[1]))
print("run", sys.argv[2], sys.argv[3], j["steps"], 1e9 / j["grain_steps_per_second"],
      1e9 * j["cpu_seconds"] / j["grain_steps"])' "$tmp/run_$st$c/summary.json" "$st" "$c" >>"$tmp/rows"
            }
            bench() {
                local steps
                steps=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["steps"])' \
                    "$tmp/run_$st$c/summary.json")
                "$build/bench_throughput" "bench_$st.toml" --steps "$steps" --warmup 0 --threads 1 \
                    ${choice[$c]} | awk -v st="$st" -v c="$c" '{
                    for (i = 1; i < NF; i++) v[$i] = $(i + 1)
                    print "bench", st, c, v["steps"], v["ns_per_grain_step"],
                          1e9 * v["cpu_seconds"] / (v["steps"] * v["grains"]) }' >>"$tmp/rows"
            }
            # The run first in odd rounds; bench takes the step count of this case's latest run
            # (round 1's in round 2).
            if ((r % 2)); then
                run
                bench
            else
                bench
                run
            fi
        done
    done
done
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$tmp/rows" <<'PY'
import statistics as st, sys
rows = {}
for line in open(sys.argv[1]):
    who, s, c, steps, wall, cpu = line.split()
    rows.setdefault((s, c, who), []).append((float(wall), float(cpu)))
print("| state | choice | wall ns/grain-step run / bench | ratio | CPU ns/grain-step run / bench | ratio |")
print("| --- | --- | --- | --- | --- | --- |")
for s in ("A", "B"):
    for c in ("double", "mixed+fma"):
        r, b = rows[(s, c, "run")], rows[(s, c, "bench")]
        rw, bw = st.median(x[0] for x in r), st.median(x[0] for x in b)
        rc, bc = st.median(x[1] for x in r), st.median(x[1] for x in b)
        print(f"| {s} | {c} | {rw:.2f} / {bw:.2f} | {rw / bw:.3f} | {rc:.2f} / {bc:.2f} | {rc / bc:.3f} |")
PY
