#!/usr/bin/env bash
# SIGINT and SIGTERM end `granflow run` cleanly: exit code 128 + signal, the logs written, the movie
# finalised and playable (ffprobe), a checkpoint written, and --resume continuing from it.
set -u
bin=$1 scene=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
for sig in INT TERM; do
    o=$tmp/$sig
    "$bin" run "$scene" --out "$o" --until 5 --set movie.interval=0.02 --set 'snapshots.times=[]' \
        --set dump.enabled=false >"$tmp/out" 2>"$tmp/err" &
    pid=$!
    sleep 3
    kill -s "$sig" "$pid"
    wait "$pid"
    rc=$?
    want=$((128 + $(kill -l "$sig")))
    [[ $rc -eq $want ]] || { echo "FAIL $sig: exit $rc, want $want"; cat "$tmp/err"; fail=1; }
    for f in timeseries.csv summary.json state.csv checkpoint.bin movie.mp4; do
        [[ -s $o/$f ]] || { echo "FAIL $sig: $f missing"; fail=1; }
    done
    ls "$o" | grep -q '\.part$' && { echo "FAIL $sig: a .part file was left"; fail=1; }
    grep -q '"interrupted" *: *true' "$o/summary.json" || { echo "FAIL $sig: summary does not say interrupted"; fail=1; }
    frames=$(ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=nb_read_frames -of csv=p=0 "$o/movie.mp4")
    [[ $frames =~ ^[0-9]+$ && $frames -gt 0 ]] || { echo "FAIL $sig: movie unreadable ($frames)"; fail=1; }
    grep -q -- "--resume $o/checkpoint.bin" "$tmp/err" || { echo "FAIL $sig: no resume hint"; cat "$tmp/err"; fail=1; }
done
# Resume the INT run for a few more milliseconds of simulated time.
t=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['simulated_seconds'])" "$tmp/INT/summary.json")
until=$(python3 -c "print($t + 0.005)")
"$bin" run --resume "$tmp/INT/checkpoint.bin" --out "$tmp/resumed" --until "$until" >/dev/null 2>"$tmp/err" \
    || { echo "FAIL resume: exit $?"; cat "$tmp/err"; fail=1; }
[[ -s $tmp/resumed/timeseries.csv ]] || { echo "FAIL resume: no timeseries"; fail=1; }
# The resumed timeseries starts with every row of the interrupted one.
head -n "$(wc -l <"$tmp/INT/timeseries.csv")" "$tmp/resumed/timeseries.csv" | cmp -s - "$tmp/INT/timeseries.csv" \
    || { echo "FAIL resume: rows before the checkpoint changed"; fail=1; }
[[ $fail -eq 0 ]] && echo "cli interrupt: all checks passed"
exit $fail
