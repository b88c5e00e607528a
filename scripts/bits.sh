#!/usr/bin/env bash
# Prints the md5 of the logs (state.csv, timeseries.csv, exits.csv) of the two short fixed runs
# that every engine or run-layer change must leave unchanged: a 0.02 s run of benchmark state A
# (bench/bench_A.toml) and a 0.3 s run of the default scene (examples/paper_24d.toml, pictures off),
# each on 1 and 2 threads. Compare the output before and after a change: it must be identical,
# and the 1- and 2-thread lines of a run must agree.
# Expected (since timeseries.csv has the window_packing column):
#   A fd643415ef33825541640ff8f0f6dd6c   P 560d73ba854e585d56861efb372ff5bc
# Before that column: A ea110fc68ca116787e92e2239cb4bfa7, P faf69580edbb3f43868734cf843a179c (the
# same state.csv and exits.csv, and timeseries.csv equal to `cut -d, -f1-8,10-` of today's).
# Usage: scripts/bits.sh [BUILD_DIR]   (default ./build)
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build}/granflow"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
off=(--set movie.enabled=false --set dump.enabled=false --set snapshots.times=[])
for t in 1 2; do
  "$bin" run bench/bench_A.toml --out "$tmp/A$t" --until 0.02 --threads "$t" >/dev/null 2>&1
  "$bin" run examples/paper_24d.toml --out "$tmp/P$t" --until 0.3 --threads "$t" "${off[@]}" >/dev/null 2>&1
done
for r in A P; do
  for t in 1 2; do
    printf '%s %s ' "$r" "$t"
    (cd "$tmp/$r$t" && cat state.csv timeseries.csv exits.csv | md5sum | cut -c1-32)
  done
done
