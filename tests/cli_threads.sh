#!/usr/bin/env bash
# `granflow run --threads N` gives the same logs, byte for byte, as one thread: a 24 d channel
# filled with 1200 grains (above the 1000 from which a team shares the steps) and the inflow on,
# so grains are added during the run; with a movie, so the captures run between the team's steps.
# Also: the summary records the thread count, and a bad --threads is refused with exit 2.
set -u
bin=$1 scene=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
for t in 1 2 3; do
    "$bin" run "$scene" --out "$tmp/t$t" --until 0.01 --threads "$t" --set fill.kind=lattice \
        --set fill.count=1200 --set movie.interval=0.005 --set 'snapshots.times=[]' \
        --set dump.enabled=false >/dev/null 2>"$tmp/err$t" || { echo "FAIL: run --threads $t"; cat "$tmp/err$t"; fail=1; }
    grep -q "\"threads\" *: *$t" "$tmp/t$t/summary.json" || { echo "FAIL: summary does not say threads $t"; fail=1; }
done
for t in 2 3; do
    for f in timeseries.csv state.csv exits.csv; do
        cmp -s "$tmp/t1/$f" "$tmp/t$t/$f" || { echo "FAIL: $f differs between 1 and $t threads"; fail=1; }
    done
done
[[ -s $tmp/t2/movie.mp4 ]] || { echo "FAIL: no movie with 2 threads"; fail=1; }
"$bin" run "$scene" --out "$tmp/bad" --threads 0 >/dev/null 2>"$tmp/errbad"
rc=$?
[[ $rc -eq 2 ]] || { echo "FAIL: --threads 0 exit $rc, want 2"; cat "$tmp/errbad"; fail=1; }
[[ ! -e $tmp/bad ]] || { echo "FAIL: --threads 0 wrote $tmp/bad"; fail=1; }
exit $fail
