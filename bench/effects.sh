#!/usr/bin/env bash
# Issue 6: what switching effects off saves. State A (dense, 2400 grains) for 0.02 s with a
# timeseries row every 0.5 ms (frequent sampling, so that the observables' cost shows), full
# physics and window observables, against mu = gamma_s = 0 (no friction, no spin) and no window.
# Alternates the two REPEATS times (default 3) and prints the median grain-steps per second.
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {  # run NAME ARGS... -> grain-steps/s
    ./build/granflow run bench/bench_A.toml --out "$tmp/$1" --force --until 0.02 --set output.interval=0.0005 \
        "${@:2}" >/dev/null
    python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['grain_steps_per_second'])" "$tmp/$1/summary.json"
}
full=() lean=()
for ((r = 0; r < reps; r++)); do
    full+=("$(run full)")
    lean+=("$(run lean --set contact.mu=0 --set contact.gamma_s=0 --set window.enabled=false)")
done
python3 - "${full[*]}" "${lean[*]}" <<'PY'
import statistics, sys
f = [float(x) for x in sys.argv[1].split()]; l = [float(x) for x in sys.argv[2].split()]
mf, ml = statistics.median(f), statistics.median(l)
print(f"full (friction, spin, window): median {mf:.4g} grain-steps/s  runs {' '.join(f'{x:.3g}' for x in f)}")
print(f"lean (no friction, no window): median {ml:.4g} grain-steps/s  runs {' '.join(f'{x:.3g}' for x in l)}")
print(f"lean / full = {ml / mf:.2f}")
PY
