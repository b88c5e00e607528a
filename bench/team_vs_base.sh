#!/usr/bin/env bash
# bench_throughput of this build against another build's (e.g. the previous commit's, built in a
# worktree of its own: git worktree add /tmp/base <commit> && cmake -S /tmp/base -B /tmp/base/build
# -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/base/build --target bench_throughput), on
# states A and B with 1 and 2 threads, REPEATS times, the two binaries alternating (the order
# swapped every repeat) so that both see the same load. Prints per case the medians of the wall
# ns per grain-step and of the CPU ns per grain-step (cpu_seconds / grain-steps; on a loaded
# machine the less noisy of the two for one thread) and the ratios this / base, and the median
# and range of the ratio of the two runs of each repeat (run next to each other: the steadier
# figure when the machine's speed drifts between repeats).
# Usage: bench/team_vs_base.sh BASE_BENCH_THROUGHPUT [REPEATS] [BUILD_DIR]   (7, ./build)
# TEAM_SET: extra words for both binaries, e.g. TEAM_SET="--set numerics.precision=mixed".
set -euo pipefail
cd "$(dirname "$0")/.."
base=$1 reps=${2:-7} new=${3:-build}/bench_throughput
read -r -a extra <<<"${TEAM_SET:-}"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for r in $(seq "$reps"); do
    for st in A B; do
        for th in 1 2; do
            if ((r % 2)); then order="base new"; else order="new base"; fi
            for w in $order; do
                bin=$base
                [[ $w == new ]] && bin=$new
                echo "$st $th $w $(nice -n 10 "$bin" "bench/bench_$st.toml" --steps 5000 \
                    --warmup 500 --threads "$th" "${extra[@]}")" >>"$out"
            done
        done
    done
done
/usr/bin/python3 - "$out" <<'PY'
import statistics as st, sys
rows = {}
for line in open(sys.argv[1]):
    f = line.split()
    d = dict(zip(f[3::2], f[4::2]))
    gs = float(d["grains"]) * float(d["steps"])
    rows.setdefault(tuple(f[:3]), []).append(
        (float(d["ns_per_grain_step"]), float(d["cpu_seconds"]) / gs * 1e9))
for s in "AB":
    for th in "12":
        b, n = rows[(s, th, "base")], rows[(s, th, "new")]
        wb, wn = st.median(x[0] for x in b), st.median(x[0] for x in n)
        cb, cn = st.median(x[1] for x in b), st.median(x[1] for x in n)
        print(f"state {s} threads {th}: wall ns/grain-step base {wb:.2f} this {wn:.2f} "
              f"this/base {wn / wb:.3f}; cpu ns base {cb:.2f} this {cn:.2f} "
              f"this/base {cn / cb:.3f}")
        pr = sorted(y[1] / x[1] for x, y in zip(b, n))
        print(f"    pairs: cpu this/base median {st.median(pr):.3f}, "
              f"quartiles {pr[len(pr) // 4]:.3f}..{pr[(3 * len(pr)) // 4]:.3f} ({len(pr)} repeats)")
PY
