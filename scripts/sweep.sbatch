#!/bin/bash
# A granflow sweep as a Slurm batch job (docs/CLUSTER.md): rank 0 hands the runs out, the other
# ranks run them, each run in its own folder under OUT on the shared file system.
#   sbatch scripts/sweep.sbatch SWEEP.toml OUT         (from the checkout; defaults below)
# Options given to sbatch override the #SBATCH lines, e.g. `sbatch --ntasks=17 ...`. Submitting
# the same job again continues the sweep: complete runs are kept, interrupted ones continue from
# their checkpoints. GRANFLOW names the binary (default ./build/granflow, from the submit folder).
# Run by tests/cli_sweep_slurm.sh on a private one-node Slurm.
#SBATCH --job-name=granflow-sweep
#SBATCH --ntasks=65               # rank 0 hands out, 64 run
#SBATCH --overcommit              # rank 0 shares a core (it sleeps between messages)
#SBATCH --cpus-per-task=1         # a run is single-threaded
#SBATCH --mem-per-cpu=500M        # a run needs about 90 MB (docs/CLUSTER.md); room to spare
#SBATCH --time=04:00:00
#SBATCH --signal=TERM@120         # SIGTERM 2 min before the time limit: every run checkpoints
set -u
cd "${SLURM_SUBMIT_DIR:-.}"
sweep=${1:-examples/paper_sweep.toml}
out=${2:-out/paper_sweep}
# --kill-on-bad-exit: a rank that dies ends the step (as mpirun ends the job): docs/CLUSTER.md.
# exec: the sweep's exit status is the job's (143 after a SIGTERM, 1 when a run failed).
exec srun --mpi=pmix --kill-on-bad-exit=1 "${GRANFLOW:-./build/granflow}" sweep "$sweep" --out "$out" --mpi
