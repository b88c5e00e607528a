#!/usr/bin/env bash
# `granflow sweep` as a user runs it: a tiny sweep writes one sweep.csv row per run with the runs'
# values; a sweep interrupted by SIGINT and continued by the same command ends with every run
# complete to `until` and the same bytes as an uninterrupted sweep (the interrupted run resumed
# from its checkpoint); a different sweep definition into the same folder, --jobs 0 and --jobs -1
# exit 2; a run that fails is reported, listed at the end (exit 1) and run again next time.
# At most two simulations at once (--jobs 2 or 1).
set -u
bin=$1 scene=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
err() { echo "FAIL $*"; fail=1; }
. "$(dirname "$0")/sweep_lib.sh"
runs=(000_width-reduced20_seed1 001_width-reduced20_seed2 002_width-reduced30_seed1 003_width-reduced30_seed2)
until=0.6
# The base scene is a copy, changed at the end to check that a changed base scene is refused too.
cp "$scene" "$tmp/scene.toml"
sweep_file "$tmp/s.toml" $until "[1, 2]"

# 1. An uninterrupted sweep: complete, one row per run with the right values.
"$bin" sweep "$tmp/s.toml" --out "$tmp/ref" --jobs 2 >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 0 ]] || { err "reference sweep: exit $rc"; cat "$tmp/err"; }
grep -q "wrote $tmp/ref/sweep.csv (4 runs, all complete)" "$tmp/err" || { err "reference sweep: no completion line"; cat "$tmp/err"; }
[[ -s $tmp/ref/sweep_definition.toml ]] || err "reference sweep: no sweep_definition.toml"
python3 - "$tmp/ref" $until 0.3 "${runs[@]}" <<'PY' || fail=1
import csv, json, math, sys
out, until, stats_from, want = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4:]
rows = list(csv.DictReader(open(out + "/sweep.csv")))
bad = []
if [r["folder"] for r in rows] != want:
    bad.append("folders %s, want %s" % ([r["folder"] for r in rows], want))
for r, seed, width in zip(rows, [1, 2, 1, 2], [0.04, 0.04, 0.06, 0.06]):
    f = r["folder"]
    if int(r["seed"]) != seed or float(r["channel.width_si"]) != width:
        bad.append("%s: seed %s width %s, want %d %g" % (f, r["seed"], r["channel.width_si"], seed, width))
    s = json.load(open(out + "/" + f + "/summary.json"))
    if s["interrupted"] or s["seed"] != seed or abs(s["simulated_seconds"] - until) > 1e-5:
        bad.append("%s: summary interrupted %s seed %s t %s" % (f, s["interrupted"], s["seed"], s["simulated_seconds"]))
    # The means over [stats_from, until] from the run's own timeseries.
    ts = list(csv.DictReader(open(out + "/" + f + "/timeseries.csv")))
    dt = s["scene"]["time"]["dt"]
    sel = [x for x in ts if float(x["t"]) >= stats_from - 0.5 * dt]
    if float(r["stats_from"]) != float(sel[0]["t"]) or float(r["stats_to"]) != float(ts[-1]["t"]):
        bad.append("%s: stats over [%s, %s], timeseries [%s, %s]" % (f, r["stats_from"], r["stats_to"], sel[0]["t"], ts[-1]["t"]))
    if abs(float(r["stats_to"]) - until) > 1e-5:
        bad.append("%s: stats_to %s, want %g" % (f, r["stats_to"], until))
    for col, name in [("mean_outflow", "outflow_rate"), ("window_density", "window_density"),
                      ("window_packing", "window_packing"),
                      ("window_T_over_m", "window_T_over_m"), ("window_contacts", "window_contacts"),
                      ("window_sin2", "window_sin2")]:
        v = [float(x[name]) for x in sel if x[name] != "nan"]
        m = sum(v) / len(v) if v else math.nan
        got = float(r[col])
        if not ((math.isnan(m) and math.isnan(got)) or abs(got - m) <= 1e-12 * max(1.0, abs(m))):
            bad.append("%s: %s = %s, mean of %s is %r" % (f, col, r[col], name, m))
    if float(r["final_n_channel"]) != float(ts[-1]["n_channel"]):
        bad.append("%s: final_n_channel %s, last row %s" % (f, r["final_n_channel"], ts[-1]["n_channel"]))
for b in bad:
    print("FAIL reference sweep.csv:", b)
sys.exit(1 if bad else 0)
PY

# 2. The same sweep interrupted (SIGINT to the sweep once its second run has written its first
# checkpoint, at t = 0.1 s of 0.6 s), then continued by the same command: every run complete to
# `until`, and the same bytes as the uninterrupted sweep.
"$bin" sweep "$tmp/s.toml" --out "$tmp/int" --jobs 1 >"$tmp/out" 2>"$tmp/err1" &
pid=$!
for ((i = 0; i < 1200; ++i)); do  # up to 60 s for the second run to reach t = 0.1 s
    [[ -e $tmp/int/${runs[1]}/checkpoint.bin ]] && break
    sleep 0.05
done
kill -INT "$pid"
wait "$pid"
rc=$?
[[ $rc -eq 130 ]] || { err "interrupted sweep: exit $rc, want 130"; cat "$tmp/err1"; }
grep -q "${runs[1]} interrupted at t = " "$tmp/err1" || { err "interrupted sweep: run 001 not reported interrupted"; cat "$tmp/err1"; }
grep -q "FAILED" "$tmp/err1" && { err "interrupted sweep: an interrupted run was reported FAILED"; cat "$tmp/err1"; }
grep -q "interrupted by signal 2: 1 of 4 runs complete, 1 interrupted" "$tmp/err1" || { err "interrupted sweep: no summary line"; cat "$tmp/err1"; }
# sweep.csv holds the complete run's row (the continued sweep rewrites it with all four).
[[ $(wc -l <"$tmp/int/sweep.csv" 2>/dev/null) -eq 2 ]] && grep -q "^[^,]*,[^,]*,1,${runs[0]}," "$tmp/int/sweep.csv" \
    || { err "interrupted sweep: sweep.csv does not hold the one complete run"; cat "$tmp/int/sweep.csv"; }
grep -q "wrote $tmp/int/sweep.csv of the complete runs" "$tmp/err1" || { err "interrupted sweep: does not say it wrote sweep.csv"; cat "$tmp/err1"; }
grep -q "interrupted by signal 2" "$tmp/int/${runs[1]}/run.log" || { err "interrupted sweep: run 001's log does not name SIGINT"; cat "$tmp/int/${runs[1]}/run.log"; }
t=$(python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(s['simulated_seconds'] if s['interrupted'] else 'no')" \
    "$tmp/int/${runs[1]}/summary.json" 2>/dev/null)
python3 -c "import sys; t=float(sys.argv[1]); sys.exit(0 if 0 < t < $until - 0.01 else 1)" "$t" 2>/dev/null \
    || err "interrupted sweep: run 001 was not stopped mid-run (its summary: t = $t); the interrupt came too early or too late"
[[ -s $tmp/int/${runs[1]}/checkpoint.bin ]] || err "interrupted sweep: run 001 has no checkpoint.bin"
"$bin" sweep "$tmp/s.toml" --out "$tmp/int" --jobs 1 >"$tmp/out" 2>"$tmp/err2"
rc=$?
[[ $rc -eq 0 ]] || { err "continued sweep: exit $rc"; cat "$tmp/err2"; }
grep -q "4 runs: 1 complete, 1 to continue from their checkpoint, 2 to start" "$tmp/err2" \
    || { err "continued sweep: did not count 1 complete, 1 to continue, 2 to start"; cat "$tmp/err2"; }
grep -q "continuing this run from its checkpoint.bin" "$tmp/int/${runs[1]}/run.log" \
    || { err "continued sweep: run 001 was not resumed from its checkpoint"; cat "$tmp/int/${runs[1]}/run.log"; }
for r in "${runs[@]}"; do
    python3 -c "import json,sys; s=json.load(open(sys.argv[1])); sys.exit(0 if not s['interrupted'] and abs(s['simulated_seconds'] - $until) < 1e-5 else 1)" \
        "$tmp/int/$r/summary.json" 2>/dev/null || err "continued sweep: $r is not complete to until = $until"
    cmp -s "$tmp/ref/$r/timeseries.csv" "$tmp/int/$r/timeseries.csv" \
        || err "continued sweep: $r/timeseries.csv differs from the uninterrupted sweep's"
done
cmp -s "$tmp/ref/sweep.csv" "$tmp/int/sweep.csv" || { err "continued sweep: sweep.csv differs from the uninterrupted sweep's"; diff "$tmp/ref/sweep.csv" "$tmp/int/sweep.csv"; }
# Given once more, nothing is left to run.
"$bin" sweep "$tmp/s.toml" --out "$tmp/int" --jobs 1 >"$tmp/out" 2>"$tmp/err3"
rc=$?
[[ $rc -eq 0 ]] && grep -q "4 complete, 0 to continue from their checkpoint, 0 to start; nothing to run" "$tmp/err3" \
    || { err "complete sweep given again: exit $rc"; cat "$tmp/err3"; }

# 3. A different sweep definition into the same folder: exit 2, nothing changed there.
refuse() {  # refuse NAME SWEEP_FILE
    cp "$tmp/ref/sweep.csv" "$tmp/csv.before"
    ls "$tmp/ref" >"$tmp/ls.before"
    "$bin" sweep "$2" --out "$tmp/ref" --jobs 2 >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    [[ $rc -eq 2 ]] || { err "$1: exit $rc, want 2"; cat "$tmp/err"; }
    grep -q "holds a different sweep" "$tmp/err" && grep -q "new --out folder" "$tmp/err" \
        || { err "$1: message does not say so"; cat "$tmp/err"; }
    cmp -s "$tmp/csv.before" "$tmp/ref/sweep.csv" || err "$1: sweep.csv changed"
    ls "$tmp/ref" | cmp -s - "$tmp/ls.before" || err "$1: the folder's runs changed"
}
sweep_file "$tmp/until.toml" 0.5 "[1, 2]"
refuse "changed until" "$tmp/until.toml"
grep -q "scene.time.until = 0.6 there, 0.5 in" "$tmp/err" || { err "changed until: message does not name the key"; cat "$tmp/err"; }
sweep_file "$tmp/seeds.toml" $until "[1, 3]"
refuse "changed seeds" "$tmp/seeds.toml"
# The same definition written differently (comments, spacing) is the same sweep.
{ echo "# a comment"; sed 's/ = /=/' "$tmp/s.toml"; } >"$tmp/same.toml"
"$bin" sweep "$tmp/same.toml" --out "$tmp/ref" --jobs 2 >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 0 ]] || { err "reformatted sweep file: exit $rc, want 0"; cat "$tmp/err"; }
# A non-empty folder that is not a sweep's.
mkdir -p "$tmp/other" && echo keep >"$tmp/other/keep.txt"
"$bin" sweep "$tmp/s.toml" --out "$tmp/other" --jobs 2 >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 && $(ls "$tmp/other") == keep.txt ]] || { err "non-sweep folder: exit $rc, want 2 and the folder unchanged"; cat "$tmp/err"; }

# 4. --jobs must be >= 1.
for j in 0 -1; do
    "$bin" sweep "$tmp/s.toml" --out "$tmp/jobs" --jobs "$j" >"$tmp/out" 2>"$tmp/err"
    rc=$?
    [[ $rc -eq 2 ]] || { err "--jobs $j: exit $rc, want 2"; cat "$tmp/err"; }
    grep -q -- "--jobs: must be at least 1" "$tmp/err" || { err "--jobs $j: no message"; cat "$tmp/err"; }
    [[ -e $tmp/jobs ]] && { err "--jobs $j: the output folder was created"; rm -rf "$tmp/jobs"; }
done

# A sweep file that cannot be read: rc 2, named as such (it said "FILE:0:").
"$bin" sweep "$tmp/none.toml" --out "$tmp/none" >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 ]] && grep -qF "none.toml: cannot read the sweep file" "$tmp/err" ||
    { err "missing sweep file: exit $rc, want 2 and 'cannot read the sweep file'"; cat "$tmp/err"; }

# 5. A run that fails (a damaged fill.file, found when the run starts): reported FAILED, listed at
# the end, exit 1; the other run's row is written; given again, the failed run is run again.
printf 'not a state file\n' >"$tmp/bad.csv"
printf 'id,x,y,vx,vy,w,r,m\n1,0.02,0.1,0,0,0,0.001,1e-06\n2,0.03,0.1,0,0,0,0.001,1e-06\n' >"$tmp/good.csv"
cat >"$tmp/f.toml" <<EOF
scene = "scene.toml"
until = 0.02
set = ["movie.enabled=false", "snapshots.times=[]", "dump.enabled=false", "fill.kind=\"file\""]
[[vary]]
key = "fill.file"
values = ["$tmp/good.csv", "$tmp/bad.csv"]
EOF
for pass in 1 2; do
    "$bin" sweep "$tmp/f.toml" --out "$tmp/fail" --jobs 1000 >"$tmp/out" 2>"$tmp/err"
    rc=$?
    [[ $rc -eq 1 ]] || { err "failed run, pass $pass: exit $rc, want 1"; cat "$tmp/err"; }
    # What runs at once: every run left, not the 1000 asked for.
    if [[ $pass -eq 1 ]]; then want="2 runs: 0 complete, 0 to continue from their checkpoint, 2 to start; 2 at a time (--jobs 1000, but only 2 to run)"
    else want="2 runs: 1 complete, 0 to continue from their checkpoint, 1 to start; 1 at a time (--jobs 1000, but only 1 to run)"; fi
    grep -qF "$want" "$tmp/err" || { err "failed run, pass $pass: first line is not '$want'"; cat "$tmp/err"; }
    grep -q "001_file-.*bad.csv_seed1 FAILED (exit 2; see " "$tmp/err" || { err "failed run, pass $pass: not reported"; cat "$tmp/err"; }
    grep -q "sweep.csv: 1 of 2 runs complete; 1 FAILED: 001_file-" "$tmp/err" || { err "failed run, pass $pass: not listed at the end"; cat "$tmp/err"; }
    [[ $(wc -l <"$tmp/fail/sweep.csv") -eq 2 ]] || { err "failed run, pass $pass: sweep.csv does not have one row"; cat "$tmp"/fail/*/run.log; }
done

# 6. A changed base scene changes every run's resolved scene: refused too.
sed -i "s/^mu = 0.4\$/mu = 0.5/" "$tmp/scene.toml"
refuse "changed base scene" "$tmp/s.toml"
grep -q "scene.contact.mu = 0.4 there, 0.5 in" "$tmp/err" || { err "changed base scene: message does not name the key"; cat "$tmp/err"; }

[[ $fail -eq 0 ]] && echo "cli sweep: all checks passed"
exit $fail
