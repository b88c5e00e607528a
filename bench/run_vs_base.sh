#!/usr/bin/env bash
# The whole `granflow run` of the paper's scene (the run layer with its observers: the clog
# detector of issue 14, the logs, the overlap check at the start) against another build's binary,
# alternating base and this build in each round so that both see the same load, single-threaded
# and pinned to the last CPU. bench_throughput times the World alone, so it cannot see what the
# run layer adds; this does. No pictures (the renderer is timed by render_bench).
# Prints each run's process CPU time (user + system, /usr/bin/time) and the median over the rounds
# of the ratios this / base, for the paper's 24 d scene (dilute) and at 34 d (turns dense).
#
# Usage: bench/run_vs_base.sh BASE_BINARY [ROUNDS] [UNTIL]   (defaults 3 rounds, 1.0 s)
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:?usage: bench/run_vs_base.sh BASE_BINARY [ROUNDS] [UNTIL]}
rounds=${2:-3}
until=${3:-1.0}
cpu=$(($(nproc) - 1))
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "== granflow run, this build ($(git describe --always --dirty --abbrev=12)) against $base, $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "runs: $rounds rounds x {24 d, 34 d} x {base, this}, examples/paper_24d.toml to $until s, no pictures, pinned to CPU $cpu"
sets=(--set movie.enabled=false --set 'snapshots.times=[]' --set dump.enabled=false --set onset.snapshot=false
      --set onset.movie=false --set "time.until=$until")
for ((r = 1; r <= rounds; r++)); do
    for w in 24 34; do
        for who in base this; do
            bin=build/granflow
            [ "$who" = base ] && bin=$base
            /usr/bin/time -f "%U %S" -o "$tmp/${who}_${w}_$r.cpu" taskset -c "$cpu" "$bin" run examples/paper_24d.toml \
                --out "$tmp/out_$who" --force "${sets[@]}" --set "channel.width={ reduced = $w }" >/dev/null 2>&1
        done
    done
done
for w in 24 34; do
    python3 - "$tmp" "$w" "$rounds" <<'PY'
import statistics, sys
tmp, w, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
def cpu(who, r):
    u, s = open(f"{tmp}/{who}_{w}_{r}.cpu").read().split()[-2:]
    return float(u) + float(s)
base = [cpu("base", r) for r in range(1, rounds + 1)]
this = [cpu("this", r) for r in range(1, rounds + 1)]
print(f"W = {w} d: CPU s base {' '.join(f'{x:.2f}' for x in base)}; this {' '.join(f'{x:.2f}' for x in this)}; "
      f"median ratio this/base {statistics.median(t / b for t, b in zip(this, base)):.3f}")
PY
done
