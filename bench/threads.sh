#!/usr/bin/env bash
# Issue 7: one thread against two on the fixed states A and B (bench_throughput, World::advance
# with a thread team), alternating 1, 2, 1, 2, ... REPEATS times (default 7) with STEPS timed
# steps (default 5000) after a 500-step warm-up; prints each run, the medians and the ratio.
# The machine must be otherwise idle: a team waits for its slowest thread, so a third busy
# process on two cores slows the two-thread run several times over (bench/RESULTS.md).
#   bash bench/threads.sh [REPEATS] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-7}
steps=${2:-5000}
[ -x build/bench_throughput ] || bash scripts/build.sh >&2
echo "machine: nproc $(nproc), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for s in A B; do
    one=() two=()
    for ((r = 0; r < reps; r++)); do
        one+=("$(./build/bench_throughput "bench/bench_$s.toml" --steps "$steps" --threads 1 | awk '{print $10}')")
        two+=("$(./build/bench_throughput "bench/bench_$s.toml" --steps "$steps" --threads 2 | awk '{print $10}')")
    done
    python3 - "$s" "${one[*]}" "${two[*]}" <<'PY'
import statistics, sys
s, one, two = sys.argv[1], [float(x) for x in sys.argv[2].split()], [float(x) for x in sys.argv[3].split()]
m1, m2 = statistics.median(one), statistics.median(two)
print(f"state {s}: ns per grain-step, 1 thread: {' '.join(f'{x:.2f}' for x in one)}  median {m1:.2f}")
print(f"state {s}: ns per grain-step, 2 threads: {' '.join(f'{x:.2f}' for x in two)}  median {m2:.2f}")
print(f"state {s}: two threads / one thread throughput = {m1 / m2:.2f}")
PY
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
