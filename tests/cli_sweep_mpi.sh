#!/usr/bin/env bash
# `granflow sweep --mpi` under Open MPI's mpirun (3 ranks on this machine: rank 0 hands out the
# runs, ranks 1 and 2 run them): the same sweep.csv and run folders (timeseries.csv, state.csv,
# exits.csv, summary.json but its timings) as the local sweep; a run that fails on one rank is
# reported and the others go on (exit 1), and is run again when the sweep is given again; a sweep
# stopped by SIGTERM to mpirun (as a job scheduler stops a job) ends its runs with checkpoints and,
# given again, ends with the same bits as the uninterrupted sweep; --jobs with --mpi is refused
# (exit 2, nothing written); --mpi with one rank runs the sweep's runs on that rank; a rank killed
# leaves no run going on, and the sweep given again continues.
# Usage: cli_sweep_mpi.sh GRANFLOW SCENE MPIEXEC
set -u
bin=$1 scene=$(realpath "$2") mpiexec=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
err() { echo "FAIL $*"; fail=1; }
. "$(dirname "$0")/sweep_lib.sh"
# As root (CI), in a container: shared memory between the ranks of this one machine.
mpi() {  # mpi N ARGS...: granflow ARGS on N ranks
    local n=$1
    shift
    "$mpiexec" --allow-run-as-root --oversubscribe --mca btl self,vader -n "$n" "$bin" "$@"
}
until=1.0  # s: long enough (about 1.5 s of wall per run) that the SIGTERM mpirun forwards lands inside a run
small_sweep "$tmp" "$until"

# What a sweep given again must find in DIR, from the run folders themselves: a run is complete
# (summary not interrupted), to continue (a checkpoint, not complete) or to start. Which runs the
# signal caught depends on how fast this machine is, so the counts are read, not assumed.
counts() {  # counts DIR -> "C complete, R to continue from their checkpoint, S to start"
    python3 - "$1" "${runs[@]}" <<'PY'
import json, os, sys
d, runs = sys.argv[1], sys.argv[2:]
c = r = 0
for run in runs:
    p = os.path.join(d, run)
    try:
        if not json.load(open(os.path.join(p, "summary.json")))["interrupted"]:
            c += 1
            continue
    except (OSError, ValueError, KeyError):
        pass
    r += os.path.exists(os.path.join(p, "checkpoint.bin"))
print(f"{c} complete, {r} to continue from their checkpoint, {len(runs) - c - r} to start")
PY
}
interrupted_mid_run() {  # interrupted_mid_run SUMMARY: interrupted before its end
    python3 -c "import json,sys; s=json.load(open(sys.argv[1])); sys.exit(0 if s['interrupted'] and 0 < s['simulated_seconds'] < $until - 0.01 else 1)" \
        "$1" 2>/dev/null
}


# 1. The local sweep, then the same sweep on 3 ranks: the same bits.
"$bin" sweep "$tmp/s.toml" --out "$tmp/local" --jobs 2 >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 0 ]] || { err "local sweep: exit $rc"; cat "$tmp/err"; }
mpi 3 sweep "$tmp/s.toml" --out "$tmp/mpi" --mpi >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 0 ]] || { err "MPI sweep: exit $rc"; cat "$tmp/out" "$tmp/err"; }
grep -q "4 runs: 0 complete, 0 to continue from their checkpoint, 4 to start; on 3 MPI ranks: rank 0 hands them out, the other 2 run one at a time each" "$tmp/err" \
    || { err "MPI sweep: first line"; cat "$tmp/err"; }
grep -q "wrote $tmp/mpi/sweep.csv (4 runs, all complete)" "$tmp/err" || { err "MPI sweep: no completion line"; cat "$tmp/err"; }
grep -q "MPI cost: MPI_Init .* s on rank 0; from a rank's request to its run's start .* ms" "$tmp/err" || { err "MPI sweep: no cost line"; cat "$tmp/err"; }
[[ $(grep -c "granflow sweep: 4 runs:" "$tmp/err") -eq 1 ]] || { err "MPI sweep: more than rank 0 printed the sweep's lines"; cat "$tmp/err"; }
same_runs "MPI sweep" "$tmp/local" "$tmp/mpi"

# 2. A run that fails (a damaged fill.file) on one rank: reported, the other run goes on, exit 1;
# given again, the failed run is run again.
printf 'not a state file\n' >"$tmp/bad.csv"
printf 'id,x,y,vx,vy,w,r,m\n1,0.02,0.1,0,0,0,0.001,1e-06\n2,0.03,0.1,0,0,0,0.001,1e-06\n' >"$tmp/good.csv"
cat >"$tmp/f.toml" <<EOF
scene = "scene.toml"
until = 0.02
set = ["movie.enabled=false", "snapshots.times=[]", "dump.enabled=false", "fill.kind=\"file\""]
[[vary]]
key = "fill.file"
values = ["$tmp/bad.csv", "$tmp/good.csv"]
EOF
for pass in 1 2; do
    mpi 3 sweep "$tmp/f.toml" --out "$tmp/fail" --mpi >"$tmp/out" 2>"$tmp/err"
    rc=$?
    [[ $rc -eq 1 ]] || { err "failed run, pass $pass: exit $rc, want 1"; cat "$tmp/err"; }
    grep -q "000_file-.*bad.csv_seed1 FAILED (exit 2; see " "$tmp/err" || { err "failed run, pass $pass: not reported"; cat "$tmp/err"; }
    grep -q "sweep.csv: 1 of 2 runs complete; 1 FAILED: 000_file-" "$tmp/err" || { err "failed run, pass $pass: not listed at the end"; cat "$tmp/err"; }
    [[ $(wc -l <"$tmp/fail/sweep.csv") -eq 2 ]] || err "failed run, pass $pass: sweep.csv does not have one row"
done
grep -q "2 runs: 1 complete, 0 to continue from their checkpoint, 1 to start" "$tmp/err" || { err "failed run, pass 2: the failed run is not to start again"; cat "$tmp/err"; }

# 3. SIGTERM to mpirun once run 001 has written its first checkpoint (2 ranks: one runs them in
# order): the run under way stops with a checkpoint, rank 0 says so (and exits 143; mpirun,
# signalled itself, exits 1), no sweep.csv; given again (on 3 ranks), it continues from what is on
# disk and ends with the local sweep's bits. On a fast machine run 001 may end before the signal
# reaches it; then a later run is the one interrupted (4 runs of ~0.5 s on one rank leave time).
# (mpirun itself in the background, so that $! is its pid)
"$mpiexec" --allow-run-as-root --oversubscribe --mca btl self,vader -n 2 "$bin" sweep "$tmp/s.toml" --out "$tmp/int" --mpi \
    >"$tmp/out" 2>"$tmp/err1" &
pid=$!
for ((i = 0; i < 1200; ++i)); do  # up to 60 s for run 001 to reach t = 0.1 s
    [[ -e $tmp/int/${runs[1]}/checkpoint.bin ]] && break
    sleep 0.05
done
kill -TERM "$pid"
wait "$pid"
rc=$?
[[ $rc -ne 0 ]] || { err "interrupted MPI sweep: exit 0"; cat "$tmp/out" "$tmp/err1"; }
hit=""
for r in "${runs[@]}"; do interrupted_mid_run "$tmp/int/$r/summary.json" && hit=$r; done
[[ -n $hit ]] || { err "interrupted MPI sweep: no run stopped mid-run"; cat "$tmp/err1"; }
[[ -z $hit ]] || grep -q "$hit interrupted at t = " "$tmp/err1" || { err "interrupted MPI sweep: $hit not reported interrupted"; cat "$tmp/err1"; }
[[ -z $hit ]] || [[ -s $tmp/int/$hit/checkpoint.bin ]] || err "interrupted MPI sweep: $hit has no checkpoint.bin"
want=$(counts "$tmp/int")
ndone=${want%% complete*}
grep -q "interrupted by signal 15: $ndone of 4 runs complete, 1 interrupted" "$tmp/err1" || { err "interrupted MPI sweep: no summary line ($ndone complete)"; cat "$tmp/err1"; }
# sweep.csv holds the runs complete by then (none: no file).
if [[ $ndone -gt 0 ]]; then
    [[ $(($(wc -l <"$tmp/int/sweep.csv" 2>/dev/null) - 1)) -eq $ndone ]] ||
        { err "interrupted MPI sweep: sweep.csv does not hold the $ndone complete runs"; cat "$tmp/int/sweep.csv"; }
else
    [[ -e $tmp/int/sweep.csv ]] && err "interrupted MPI sweep: wrote a sweep.csv without a complete run"
fi
mpi 3 sweep "$tmp/s.toml" --out "$tmp/int" --mpi >"$tmp/out" 2>"$tmp/err2"
rc=$?
[[ $rc -eq 0 ]] || { err "continued MPI sweep: exit $rc"; cat "$tmp/err2"; }
grep -q "4 runs: $want" "$tmp/err2" || { err "continued MPI sweep: did not count $want"; cat "$tmp/err2"; }
[[ -z $hit ]] || grep -q "continuing this run from its checkpoint.bin" "$tmp/int/$hit/run.log" || err "continued MPI sweep: $hit was not resumed"
same_runs "continued MPI sweep" "$tmp/local" "$tmp/int"

# 4. --jobs with --mpi: exit 2, nothing written.
mpi 3 sweep "$tmp/s.toml" --out "$tmp/jobs" --mpi --jobs 2 >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 ]] || { err "--jobs with --mpi: exit $rc, want 2"; cat "$tmp/err"; }
grep -q -- "--jobs with --mpi" "$tmp/err" || { err "--jobs with --mpi: no message"; cat "$tmp/err"; }
[[ -e $tmp/jobs ]] && err "--jobs with --mpi: the output folder was created"

# 5. One rank runs the sweep itself (the local sweep's child processes, one at a time).
rm -rf "$tmp/fail"
mpi 1 sweep "$tmp/f.toml" --out "$tmp/fail" --mpi >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 1 ]] || { err "1-rank MPI sweep: exit $rc, want 1"; cat "$tmp/err"; }
grep -q "2 runs: 0 complete, 0 to continue from their checkpoint, 2 to start; on 1 MPI rank, which runs them one at a time" "$tmp/err" \
    || { err "1-rank MPI sweep: first line"; cat "$tmp/err"; }
grep -q "sweep.csv: 1 of 2 runs complete; 1 FAILED: 000_file-" "$tmp/err" || { err "1-rank MPI sweep: not its end"; cat "$tmp/err"; }

# 6. A rank killed (SIGKILL) while its run is under way: the job ends (MPI's default), the killed
# rank's run gets SIGTERM from its end and stops with a checkpoint, as the other rank's run does
# (no run goes on unseen); given again, the sweep continues them and ends with the local bits.
"$mpiexec" --allow-run-as-root --oversubscribe --mca btl self,vader -n 3 "$bin" sweep "$tmp/s.toml" --out "$tmp/dead" --mpi \
    >"$tmp/out" 2>"$tmp/err1" &
pid=$!
for ((i = 0; i < 1200; ++i)); do  # both runs under way, each past its first checkpoint
    [[ -e $tmp/dead/${runs[0]}/checkpoint.bin && -e $tmp/dead/${runs[1]}/checkpoint.bin ]] && break
    sleep 0.05
done
child=$(pgrep -f -- "--out $tmp/dead/${runs[1]} ")
rank=$(ps -o ppid= -p "$child" | tr -d ' ')
[[ -n $rank ]] && kill -KILL "$rank"
wait "$pid"
rc=$?
[[ $rc -ne 0 ]] || err "killed rank: mpirun exit 0"
for ((i = 0; i < 100; ++i)); do  # up to 5 s for the runs to write their checkpoints
    pgrep -f -- "--out $tmp/dead/" >/dev/null || break
    sleep 0.05
done
left=$(pgrep -f -- "--out $tmp/dead/")
[[ -n $left ]] && { err "killed rank: a run goes on after the job ended"; kill -KILL $left; }
# The killed rank's run (001 was under way at the kill unless it had just ended) stops on SIGTERM.
if [[ -n $child ]]; then
    interrupted_mid_run "$tmp/dead/${runs[1]}/summary.json" && { grep -q "interrupted by signal 15" "$tmp/dead/${runs[1]}/run.log" \
        || { err "killed rank: its run did not stop on SIGTERM"; cat "$tmp/dead/${runs[1]}/run.log"; }; }
fi
hit=""
for r in "${runs[@]}"; do interrupted_mid_run "$tmp/dead/$r/summary.json" && hit=$r; done
[[ -n $hit ]] || err "killed rank: no run was stopped mid-run by the job's end"
want=$(counts "$tmp/dead")
[[ $want == "4 complete"* ]] && err "killed rank: every run had ended before the kill (the check saw nothing)"
mpi 3 sweep "$tmp/s.toml" --out "$tmp/dead" --mpi >"$tmp/out" 2>"$tmp/err2"
rc=$?
[[ $rc -eq 0 ]] || { err "sweep after a killed rank: exit $rc"; cat "$tmp/err2"; }
grep -q "4 runs: $want" "$tmp/err2" || { err "sweep after a killed rank: did not count $want"; cat "$tmp/err2"; }
same_runs "sweep after a killed rank" "$tmp/local" "$tmp/dead"

[[ $fail -eq 0 ]] && echo "cli sweep mpi: all checks passed"
exit $fail
