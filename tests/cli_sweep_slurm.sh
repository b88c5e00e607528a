#!/usr/bin/env bash
# `granflow sweep --mpi` under Slurm: scripts/sweep.sbatch (the batch script of docs/CLUSTER.md,
# `srun --mpi=pmix` inside the job) on a private one-node Slurm cluster that this test starts and
# stops itself (its own munged, slurmctld and slurmd, configuration, ports and spool folders under
# a temporary folder; nothing of the machine's own Slurm, if any, is touched). Checked:
#   1. the batch job on 3 ranks gives the same sweep.csv and run folders as the local sweep;
#   2. `scancel --signal=TERM` (what a job's time limit with --signal sends) stops the job's runs
#      with checkpoints; the same job submitted again ends with the local sweep's bits;
#   3. a rank killed (SIGKILL) ends the job (srun --kill-on-bad-exit), and the same job submitted
#      again ends with the local sweep's bits.
# Needs root (slurmd runs jobs as their user) and Debian's slurm-wlm and munge (scripts/setup.sh
# installs them); without them it is skipped (exit 77, CTest's SKIP_RETURN_CODE).
# Usage: cli_sweep_slurm.sh GRANFLOW SCENE SBATCH_SCRIPT
set -u
bin=$(realpath "$1") scene=$(realpath "$2") job=$(realpath "$3")
. "$(dirname "$0")/slurm_lib.sh"
slurm_check_tools
slurm_test_setup
. "$(dirname "$0")/sweep_lib.sh"
slurm_start "$tmp" || exit 1

# --- The sweep: 4 runs of 1 s (about 1.5 s of wall each), as tests/cli_sweep_mpi.sh.
small_sweep "$tmp" 1.0
submit() {  # submit OUT LOG: the job id (the job runs in $tmp, writes the sweep into OUT, its output into LOG)
    (cd "$tmp" && GRANFLOW=$bin sbatch --parsable --ntasks=3 --overcommit --time=10 --output="$2" "$job" "$tmp/s.toml" "$1")
}
wait_done() {  # wait_done JOB SECONDS: until the job has left the queue (a failure if not)
    slurm_wait "$1" "$2" || { fail=1; return 1; }
}

"$bin" sweep "$tmp/s.toml" --out "$tmp/local" --jobs 2 >"$tmp/local.log" 2>&1 || { err "local sweep failed"; cat "$tmp/local.log"; }

# 1. The batch job on 3 ranks: the local sweep's bits.
id=$(submit slurm slurm.log) || err "sbatch refused the job"
wait_done "$id" 120
grep -q "all complete" "$tmp/slurm.log" 2>/dev/null || { err "the batch sweep did not complete all its runs"; cat "$tmp/slurm.log"; }
grep -q "MPI" "$tmp/slurm.log" || { err "the batch sweep did not run on MPI ranks"; cat "$tmp/slurm.log"; }
[ -f "$tmp/slurm/sweep.csv" ] && same_runs "slurm" "$tmp/local" "$tmp/slurm"

# 2. SIGTERM from the scheduler, then the same job again.
id=$(submit term term1.log) || err "sbatch refused the second job"
started=0
for _ in $(seq 1 120); do  # until a run has written a checkpoint (it is then inside a run)
    if compgen -G "$tmp/term/*/checkpoint.bin" >/dev/null; then started=1; break; fi
    sleep 0.25
done
[ $started -eq 1 ] || err "no run of the second job started"
scancel --signal=TERM "$id"
wait_done "$id" 120
grep -q "interrupted by signal 15" "$tmp/term1.log" || { err "the signalled sweep did not say it was interrupted"; cat "$tmp/term1.log"; }
[ -f "$tmp/term/sweep.csv" ] && err "the signalled sweep wrote sweep.csv"
python3 - "$tmp/term" "${runs[@]}" <<'PY' || err "no interrupted run left a checkpoint to continue from"
import json, os, sys
d, runs = sys.argv[1], sys.argv[2:]
ok = 0
for r in runs:
    p = os.path.join(d, r)
    try:
        s = json.load(open(os.path.join(p, "summary.json")))
    except (OSError, ValueError):
        continue
    ok += s["interrupted"] and os.path.exists(os.path.join(p, "checkpoint.bin"))
sys.exit(0 if ok else 1)
PY
id=$(submit term term2.log) || err "sbatch refused the third job"
wait_done "$id" 120
grep -q "to continue from their checkpoint" "$tmp/term2.log" || { err "the job given again did not plan the sweep"; cat "$tmp/term2.log"; }
grep -q "all complete" "$tmp/term2.log" || { err "the job given again did not complete the sweep"; cat "$tmp/term2.log"; }
[ -f "$tmp/term/sweep.csv" ] && same_runs "slurm, interrupted and continued" "$tmp/local" "$tmp/term"

# 3. A rank that dies (SIGKILL to rank 2's process): srun --kill-on-bad-exit ends the job instead
# of leaving rank 0 waiting; the same job given again completes the sweep with the local bits.
id=$(submit dies dies1.log) || err "sbatch refused the fourth job"
victim=""
for _ in $(seq 1 120); do  # rank 2, once a run of the sweep has a checkpoint
    if compgen -G "$tmp/dies/*/checkpoint.bin" >/dev/null; then
        for p in $(pgrep -f "sweep $tmp/s.toml --out dies --mpi"); do
            tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx "SLURM_PROCID=2" && victim=$p
        done
        [ -n "$victim" ] && break
    fi
    sleep 0.25
done
if [ -z "$victim" ]; then
    err "rank 2 of the fourth job not found"
    scancel "$id"
else
    kill -9 "$victim"
    wait_done "$id" 60 || err "the job did not end within 60 s of its rank's death"
fi
id=$(submit dies dies2.log) || err "sbatch refused the fifth job"
wait_done "$id" 120
grep -q "all complete" "$tmp/dies2.log" || { err "the job given again after a dead rank did not complete"; cat "$tmp/dies1.log" "$tmp/dies2.log"; }
[ -f "$tmp/dies/sweep.csv" ] && same_runs "slurm, a rank killed and continued" "$tmp/local" "$tmp/dies"
[ $fail -eq 0 ] && echo "PASS: the batch job's sweep, the signalled one and the one with a dead rank, continued, equal the local sweep"
exit $fail
