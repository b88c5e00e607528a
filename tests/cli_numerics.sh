#!/usr/bin/env bash
# The numerics choices (numerics.precision, numerics.fma; docs/SCENE.md "Numerics") keep the
# determinism rule within each choice: a run's logs are the same bytes on 1 and 2 threads and with
# GRANFLOW_PAIR_KERNEL=portable as with the AVX-512 kernel; each choice changes the logs against the
# default (the key reaches the force loop); a run resumed from its checkpoint ends with the logs of
# the uninterrupted run (the choice travels in the checkpoint with the scene), and a resume may not
# change the choice.
# Usage: cli_numerics.sh GRANFLOW SCENE
set -u
bin=$1 scene=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
off=(--set movie.enabled=false --set dump.enabled=false --set 'snapshots.times=[]' --set checkpoint.interval=0.02)
logs() { (cd "$1" && cat state.csv timeseries.csv exits.csv | md5sum | cut -c1-32); }
"$bin" run "$scene" --out "$tmp/default" --until 0.06 "${off[@]}" >/dev/null 2>&1 || { echo "FAIL: default run"; fail=1; }
ref=$(logs "$tmp/default")
for c in "double true" "mixed false" "mixed true"; do
    set -- $c
    ch=(--set numerics.precision=$1 --set numerics.fma=$2)
    name="$1-fma_$2"
    "$bin" run "$scene" --out "$tmp/$name-1" --until 0.06 "${off[@]}" "${ch[@]}" >/dev/null 2>"$tmp/err" \
        || { echo "FAIL $name: run"; cat "$tmp/err"; fail=1; continue; }
    one=$(logs "$tmp/$name-1")
    [[ $one != "$ref" ]] || { echo "FAIL $name: the same logs as the default"; fail=1; }
    "$bin" run "$scene" --out "$tmp/$name-2" --until 0.06 --threads 2 "${off[@]}" "${ch[@]}" >/dev/null 2>&1
    [[ $(logs "$tmp/$name-2") == "$one" ]] || { echo "FAIL $name: 2 threads differ from 1"; fail=1; }
    GRANFLOW_PAIR_KERNEL=portable "$bin" run "$scene" --out "$tmp/$name-p" --until 0.06 "${off[@]}" "${ch[@]}" >/dev/null 2>&1
    [[ $(logs "$tmp/$name-p") == "$one" ]] || { echo "FAIL $name: the portable kernel differs"; fail=1; }
    # Interrupted at 0.04 s (its checkpoint), resumed to 0.06 s.
    "$bin" run "$scene" --out "$tmp/$name-r" --until 0.04 "${off[@]}" "${ch[@]}" >/dev/null 2>&1
    "$bin" run --resume "$tmp/$name-r/checkpoint.bin" --out "$tmp/$name-r2" --until 0.06 >/dev/null 2>"$tmp/err" \
        || { echo "FAIL $name: resume"; cat "$tmp/err"; fail=1; }
    [[ $(logs "$tmp/$name-r2") == "$one" ]] || { echo "FAIL $name: the resumed run's logs differ"; fail=1; }
done
# A resume may not change the choice: refused as bad input naming the key.
"$bin" run --resume "$tmp/mixed-fma_false-r/checkpoint.bin" --out "$tmp/changed" --until 0.06 \
    --set numerics.precision=double >/dev/null 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 ]] && grep -q "numerics.precision" "$tmp/err" || { echo "FAIL: changing numerics.precision on resume: exit $rc"; cat "$tmp/err"; fail=1; }
exit $fail
