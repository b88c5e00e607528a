#!/usr/bin/env bash
# Tries LAMMPS settings on one state and prints, for each, the median over REPEATS of the loop
# time and its Pair, Neigh and Modify rows in ns per atom-step, the settings run in turn within
# each repeat (so they share the machine's load). How the deck's defaults were chosen (README.md).
#
# Usage: bench/lammps/sweep_settings.sh STATE.csv REPEATS STEPS 'SETTINGS' ['SETTINGS' ...]
#   SETTINGS: lmp arguments, e.g. '-var skin 1e-4' or '-var newton on -var sortevery 0'; '' = defaults
# Example: bench/lammps/sweep_settings.sh bench/states/A.csv 3 3000 '' '-var skin 1e-3' '-var skin 1e-4'
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
state=$1 repeats=$2 steps=$3
shift 3
export OMP_NUM_THREADS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 "$here/state_to_data.py" "$state" "$tmp/s.data" 2>/dev/null
for ((r = 1; r <= repeats; r++)); do
    k=0
    for settings in "$@"; do
        k=$((k + 1))
        # shellcheck disable=SC2086  # the settings are words for lmp
        lmp -in "$here/in.granflow_state" -var here "$here" -var data "$tmp/s.data" \
            -var steps "$steps" -var warmup 300 $settings -log "$tmp/run_${k}_$r.log" \
            -screen none -nocite >/dev/null
    done
done
python3 - "$tmp" "$repeats" "$steps" "$@" <<'PY'
import re, statistics, sys
tmp, repeats, steps, settings = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]
def read(path):
    t = open(path).read()
    n = (int(re.findall(r"^GF atoms_before (\d+)", t, re.M)[-1]) +
         int(re.findall(r"^GF atoms_after (\d+)", t, re.M)[-1])) / 2
    tab = t[t.rindex("MPI task timing breakdown"):]
    row = lambda name: float(re.search(rf"^{name}\s*\|[^|]*\|([^|]*)\|", tab, re.M).group(1))
    loop = float(re.findall(r"^Loop time of ([0-9.eE+-]+)", t, re.M)[-1])
    builds = int(re.findall(r"^Neighbor list builds = (\d+)", t, re.M)[-1])
    neighs = float(re.findall(r"^Ave neighs/atom = ([0-9.eE+-]+)", t, re.M)[-1])
    f = 1e9 / (steps * n)
    return loop * f, row("Pair") * f, row("Neigh") * f, row("Modify") * f, builds, neighs
print(f"{'settings':40s} {'loop':>7s} {'pair':>7s} {'neigh':>7s} {'modify':>7s} {'builds':>7s} {'neighs/atom':>11s}   (ns/atom-step, median of {repeats})")
for k, s in enumerate(settings, start=1):
    runs = [read(f"{tmp}/run_{k}_{r}.log") for r in range(1, repeats + 1)]
    m = [statistics.median(x[i] for x in runs) for i in range(4)]
    print(f"{s or '(defaults)':40s} {m[0]:7.1f} {m[1]:7.1f} {m[2]:7.1f} {m[3]:7.1f} {runs[-1][4]:7d} {runs[-1][5]:11.2f}")
PY
