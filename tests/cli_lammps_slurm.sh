#!/usr/bin/env bash
# One large simulation's batch script (scripts/lammps.sbatch, docs/CLUSTER.md "One large
# simulation": `srun --mpi=pmix lmp -in in.granflow` in the exported folder) on a private one-node
# Slurm cluster that this test starts and stops itself (tests/slurm_lib.sh). A hopper
# (bench/lammps/export/hopper.toml, to 0.25 s: the gate opens at 0.15 s) exported by `granflow
# export lammps`, submitted with sbatch on 2 tasks (its memory request lowered to fit the private
# node), and the same export run by lmp on 1 rank here.
# Checked: the job ends within 300 s having run LAMMPS on 2 MPI ranks (log.lammps: "on 2 procs");
# its dumps hold the same timesteps as the 1-rank run's and the same first frame (the exported
# fill, sorted by id; a decomposed run writes its atoms in another order); and `granflow analyze`
# reads them back, one row per frame, as many as from the 1-rank run.
# Skipped (77) without root, Debian's slurm-wlm and munge, or lmp.
# Usage: cli_lammps_slurm.sh GRANFLOW SCENE SBATCH_SCRIPT
set -u
bin=$(realpath "$1") scene=$(realpath "$2") job=$(realpath "$3")
command -v lmp >/dev/null || { echo "SKIP: lmp not installed (Debian's lammps)"; exit 77; }
. "$(dirname "$0")/slurm_lib.sh"
slurm_check_tools
slurm_test_setup
slurm_start "$tmp" || exit 1

"$bin" export lammps "$scene" --out "$tmp/job" --set time.until=0.25 >/dev/null 2>"$tmp/warn" ||
    { cat "$tmp/warn"; exit 1; }
cp -r "$tmp/job" "$tmp/one"
(cd "$tmp/one" && lmp -in in.granflow -log log.lammps >lmp.out 2>&1) ||
    { err "lmp on 1 rank"; tail "$tmp/one/lmp.out"; }
id=$(cd "$tmp/job" && sbatch --parsable --ntasks=2 --overcommit --mem-per-cpu=200M --time=10 --output=job.log "$job") ||
    { err "sbatch refused the job"; exit 1; }
slurm_wait "$id" 300 || fail=1
grep -Eq "^Loop time of .* on 2 procs" "$tmp/job/log.lammps" 2>/dev/null ||
    { err "the job did not run LAMMPS on 2 ranks"; cat "$tmp/job/job.log"; tail -5 "$tmp/job/log.lammps"; }

/usr/bin/python3 - "$tmp/one/grains.dump" "$tmp/job/grains.dump" <<'PY' || err "the job's dump against the 1-rank run's"
import sys
def frames(path):  # [(timestep, header lines, sorted atom lines)]
    lines = open(path).read().split("\n")
    out, i = [], 0
    while i < len(lines):
        if lines[i] == "ITEM: TIMESTEP":
            step = int(lines[i + 1])
            j = lines.index("ITEM: NUMBER OF ATOMS", i)
            n = int(lines[j + 1])
            k = next(m for m in range(j, len(lines)) if lines[m].startswith("ITEM: ATOMS"))
            out.append((step, lines[k], sorted(lines[k + 1:k + 1 + n], key=lambda l: int(l.split()[0]))))
            i = k + 1 + n
        else:
            i += 1
    return out
one, two = frames(sys.argv[1]), frames(sys.argv[2])
ok = True
if [f[0] for f in one] != [f[0] for f in two] or len(one) < 10:
    print("timesteps differ: %d frames on 1 rank, %d on 2" % (len(one), len(two))); ok = False
elif one[0][1:] != two[0][1:]:
    print("the first frame differs"); ok = False
print("frames: %d, grains in the first: %d" % (len(two), len(two[0][2]) if two else 0))
sys.exit(0 if ok else 1)
PY
for run in one job; do
    "$bin" analyze "$tmp/$run/grains.dump" --scene "$scene" --out "$tmp/an_$run" >"$tmp/an_$run.log" 2>&1 ||
        { err "analyze on the $run run's dump"; cat "$tmp/an_$run.log"; }
done
rows() { [ -f "$1" ] && wc -l <"$1" || echo 0; }
[ "$(rows "$tmp/an_job/timeseries.csv")" -gt 10 ] &&
    [ "$(rows "$tmp/an_job/timeseries.csv")" = "$(rows "$tmp/an_one/timeseries.csv")" ] ||
    err "analyze: $(rows "$tmp/an_job/timeseries.csv") rows from the job's dump, $(rows "$tmp/an_one/timeseries.csv") from the 1-rank run's"
[ $fail -eq 0 ] && echo "PASS: scripts/lammps.sbatch ran the export on 2 ranks under Slurm; its dumps match the 1-rank run's frames and come back through analyze"
exit $fail
