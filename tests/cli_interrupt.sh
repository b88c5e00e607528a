#!/usr/bin/env bash
# SIGINT and SIGTERM end `granflow run` cleanly: exit code 128 + signal, the logs written, the movie
# finalised and playable (ffprobe), a checkpoint written, and --resume continuing from it. A
# damaged, truncated or extended checkpoint, an --until not after its time, or a --set of a key
# that changes the physics is exit 2 before the output folder is made; an output key may be set.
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
    # Nothing lost: the frames are drawn and encoded on a worker thread (render::PictureQueue),
    # and the movie closed at the signal holds every frame captured, one at the step nearest each
    # multiple k of movie.interval (Run::step_of: llround(k 0.02 / dt)) up to the last step run.
    want_frames=$(python3 -c '
import json, sys
s = json.load(open(sys.argv[1]))
dt, steps = s["scene"]["time"]["dt"], s["steps"]
k = 0
while round(k * 0.02 / dt) <= steps: k += 1
print(k)' "$o/summary.json" 2>&1)
    [[ $frames == "$want_frames" ]] || { echo "FAIL $sig: movie has $frames frames, the run captured $want_frames"; fail=1; }
    grep -q -- "--resume $o/checkpoint.bin" "$tmp/err" || { echo "FAIL $sig: no resume hint"; cat "$tmp/err"; fail=1; }
done
t=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['simulated_seconds'])" "$tmp/INT/summary.json")
until=$(python3 -c "print($t + 0.005)")
# A resume refused as bad input: exit 2, one short message, and no output folder made.
refused() {  # NAME WANTED-MESSAGE ARGS...
    local name=$1 want=$2
    shift 2
    "$bin" run "$@" --out "$tmp/$name" >/dev/null 2>"$tmp/err"
    local rc=$?
    [[ $rc -eq 2 ]] || { echo "FAIL $name: exit $rc, want 2"; cat "$tmp/err"; fail=1; }
    grep -qF -- "$want" "$tmp/err" || { echo "FAIL $name: no '$want' in:"; cat "$tmp/err"; fail=1; }
    [[ $(wc -l <"$tmp/err") -le 2 ]] || { echo "FAIL $name: more than a short message:"; cat "$tmp/err"; fail=1; }
    [[ ! -e $tmp/$name ]] || { echo "FAIL $name: $tmp/$name was made:"; ls -R "$tmp/$name"; fail=1; }
}
# Damaged copies of the checkpoint: 8 bytes of 0x7f over the embedded scene text, the grain arrays
# and the end; cut short; bytes appended.
mkdir "$tmp/damaged"
python3 -c '
import sys
data = open(sys.argv[1], "rb").read()
n = len(data)
def put(name, b):
    open(sys.argv[2] + "/" + name + ".bin", "wb").write(b)
for off in [40, 2000, 100000, 125000, n // 2, n - 8]:
    if off + 8 <= n:
        put("over%d" % off, data[:off] + b"\x7f" * 8 + data[off + 8:])
put("cut60000", data[:min(60000, n // 2)])
put("cut_last", data[:-1])
put("trailing", data + b"garbage")
' "$tmp/INT/checkpoint.bin" "$tmp/damaged"
for f in "$tmp"/damaged/*.bin; do
    refused "bad_$(basename "$f" .bin)" "--resume $f: damaged or truncated checkpoint" --resume "$f" --until "$until"
done
# --until not after the checkpoint's time; a --set that would change the physics.
refused until_equal "is not after the checkpoint's time" --resume "$tmp/INT/checkpoint.bin" --until "$t"
refused until_before "--until 0.01 s is not after the checkpoint's time" --resume "$tmp/INT/checkpoint.bin" --until 0.01
refused set_width "channel.width" --resume "$tmp/INT/checkpoint.bin" --until "$until" --set channel.width=0.05
refused set_seed "run.seed" --resume "$tmp/INT/checkpoint.bin" --until "$until" --set movie.enabled=false \
    --set run.seed=2
# Resume the INT run for a few more milliseconds of simulated time, with output keys changed:
# dumps, which the interrupted run had off.
"$bin" run --resume "$tmp/INT/checkpoint.bin" --out "$tmp/resumed" --until "$until" --set dump.enabled=true \
    --set dump.interval=0.001 --set frames.enabled=true --set frames.interval=0.001 >/dev/null 2>"$tmp/err" \
    || { echo "FAIL resume: exit $?"; cat "$tmp/err"; fail=1; }
[[ -s $tmp/resumed/timeseries.csv ]] || { echo "FAIL resume: no timeseries"; fail=1; }
ls "$tmp"/resumed/dumps/dump_*.xyz >/dev/null 2>&1 || { echo "FAIL resume: --set dump.enabled=true wrote no dumps"; fail=1; }
# Frames are numbered by their time (frame_<k>.png at t = k frames.interval), so the resumed run's
# continue the interrupted run's numbers: its first is k = round(t / 0.001) or the one after.
first=$(ls "$tmp/resumed/frames" 2>/dev/null | sort | head -n 1 | sed 's/^frame_0*\([0-9][0-9]*\)\.png$/\1/')
want=$(python3 -c "print(round($t / 0.001))")
[[ $first =~ ^[0-9]+$ ]] && (( first == want || first == want + 1 )) \
    || { echo "FAIL resume: first frame number '$first', expected $want or $((want + 1)) (t = $t s)"; fail=1; }
# The resumed timeseries starts with every row of the interrupted one.
head -n "$(wc -l <"$tmp/INT/timeseries.csv")" "$tmp/resumed/timeseries.csv" | cmp -s - "$tmp/INT/timeseries.csv" \
    || { echo "FAIL resume: rows before the checkpoint changed"; fail=1; }
[[ $fail -eq 0 ]] && echo "cli interrupt: all checks passed"
exit $fail
