#!/usr/bin/env bash
# Issue 7: one thread against two on the fixed states A and B (bench_throughput, World::advance
# with a thread team). Each of REPEATS rounds (default 7) runs, in turn, one thread pinned to CPU 0,
# one thread pinned to CPU 1, and two threads on both, each STEPS timed steps (default 5000) after
# a 500-step warm-up; printed: each run, the medians, and the two-thread throughput against one
# core's: against the mean of the two cores (the speed-up a team of two gets over one thread on
# either core, on average), against the faster core (the worst case), and the team's efficiency
# (two-thread throughput over the sum of both cores' one-thread throughputs).
# Why per core: on this VM the two vCPUs do not run equally fast. Measured 2026-12-13 13:00 UTC
# with two single-threaded runs pinned one per CPU at the same time: 25 ns per grain-step on CPU 0
# and 19 on CPU 1, each as fast as when run alone (the cores are independent; one is slowed by
# something outside the VM, and which one changes over minutes). An unpinned one-thread run lands
# on either, so a ratio against it measures the scheduler as much as the team.
# Each round starts with bench_core_latency (a cache line's round trip between CPU 0 and CPU 1),
# printed per round: the team's speed-up follows it on this VM (107 ns: 1.71x; 450 ns: 1.43x).
# The machine must be otherwise idle: a team waits for its slowest thread, so a third busy
# process on two cores slows the two-thread run several times over (bench/RESULTS.md).
#   bash bench/threads.sh [REPEATS] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-7}
steps=${2:-5000}
[ -x build/bench_throughput ] && [ -x build/bench_core_latency ] || bash scripts/build.sh >&2
ncpu=$(nproc)
if [ "$ncpu" -lt 2 ]; then
    echo "threads.sh: needs 2 CPUs, this machine has $ncpu" >&2
    exit 2
fi
echo "machine: nproc $ncpu, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
run() { awk '{print $10}' < <("$@"); }
for s in A B; do
    c0=() c1=() two=() lat=()
    for ((r = 0; r < reps; r++)); do
        lat+=("$(awk '{print $7}' < <(./build/bench_core_latency 0 1 50000))")
        c0+=("$(run taskset -c 0 ./build/bench_throughput "bench/bench_$s.toml" --steps "$steps" --threads 1)")
        c1+=("$(run taskset -c 1 ./build/bench_throughput "bench/bench_$s.toml" --steps "$steps" --threads 1)")
        two+=("$(run taskset -c 0,1 ./build/bench_throughput "bench/bench_$s.toml" --steps "$steps" --threads 2)")
    done
    python3 - "$s" "${c0[*]}" "${c1[*]}" "${two[*]}" "${lat[*]}" <<'PY'
import statistics, sys
s = sys.argv[1]
c0, c1, two, lat = ([float(x) for x in a.split()] for a in sys.argv[2:6])
m0, m1, m2 = (statistics.median(v) for v in (c0, c1, two))
fmt = lambda v: " ".join(f"{x:.2f}" for x in v)
print(f"state {s}: ns per grain-step, 1 thread on CPU 0: {fmt(c0)}  median {m0:.2f}")
print(f"state {s}: ns per grain-step, 1 thread on CPU 1: {fmt(c1)}  median {m1:.2f}")
print(f"state {s}: ns per grain-step, 2 threads:        {fmt(two)}  median {m2:.2f}")
mean_one = (1 / m0 + 1 / m1) / 2  # throughput, grain-steps per ns
print(f"state {s}: two threads / one thread throughput: {1 / m2 / mean_one:.2f} against the mean "
      f"core, {min(m0, m1) / m2:.2f} against the faster core; efficiency "
      f"{1 / m2 / (1 / m0 + 1 / m1):.2f}")
# Round by round (the three runs of a round are seconds apart, so they see the same machine):
per = [(1 / t) / ((1 / a + 1 / b) / 2) for a, b, t in zip(c0, c1, two)]
print(f"state {s}: per round, against the mean core: {' '.join(f'{x:.2f}' for x in per)}  "
      f"median {statistics.median(per):.2f}")
print(f"state {s}: per round, core-to-core round trip before it (ns): "
      f"{' '.join(f'{x:.0f}' for x in lat)}")
PY
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
