#!/usr/bin/env bash
# The tangential spring's cost, and the default path against another build (issue 16).
# bench_throughput (ns per grain-step over --steps steps after a warm-up, sources included) on
# states A and B: (1) the default (viscous) law with this build against BASE's bench_throughput;
# (2) this build's spring (bench_X_spring.toml) against its viscous law. Alternating, pinned to
# one core (taskset -c 1), REPEATS rounds; medians and ranges of the wall-time ns per grain-step
# and of the CPU-time one (the machine is shared: the CPU time leaves out the other processes'
# turns). Usage: bench/spring_cost.sh BASE_BENCH_THROUGHPUT [REPEATS] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
base=$1 repeats=${2:-5} steps=${3:-20000}
new=./build/bench_throughput
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for r in $(seq "$repeats"); do
  for cfg in "base A $base bench/bench_A.toml" "new A $new bench/bench_A.toml" \
             "spring A $new bench/bench_A_spring.toml" \
             "base B $base bench/bench_B.toml" "new B $new bench/bench_B.toml" \
             "spring B $new bench/bench_B_spring.toml"; do
    set -- $cfg
    line=$(taskset -c 1 "$3" "$4" --steps "$steps" --warmup 500)
    echo "$1 $2 $line" >>"$out"
  done
done
/usr/bin/python3 - "$out" <<'PY'
import sys, statistics as st
rows = {}
for line in open(sys.argv[1]):
    f = line.split()
    kv = dict(zip(f[2::2], f[3::2]))
    wall = float(kv["ns_per_grain_step"])
    cpu = wall * float(kv["cpu_seconds"]) / float(kv["seconds"])
    rows.setdefault((f[0], f[1]), []).append((wall, cpu))
def med(k, i):
    v = [x[i] for x in rows[k]]
    return st.median(v), min(v), max(v)
for s in "AB":
    for name in ("base", "new", "spring"):
        w, c = med((name, s), 0), med((name, s), 1)
        print(f"{s} {name:6s} wall ns/grain-step median {w[0]:.2f} (range {w[1]:.2f}-{w[2]:.2f})  "
              f"cpu {c[0]:.2f} ({c[1]:.2f}-{c[2]:.2f})  n={len(rows[(name, s)])}")
    for a, b in (("new", "base"), ("spring", "new")):
        print(f"{s} {a}/{b}: wall {med((a, s), 0)[0] / med((b, s), 0)[0]:.3f}  "
              f"cpu {med((a, s), 1)[0] / med((b, s), 1)[0]:.3f}")
PY
