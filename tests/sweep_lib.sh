# Shared by tests/cli_sweep.sh, cli_sweep_mpi.sh and cli_sweep_slurm.sh (sourced): the small sweep
# they run and the comparison of two sweeps' run folders. Needs $scene and an err() function.

# sweep_file FILE UNTIL SEEDS: a sweep of the widths 20 and 30 d over SEEDS (a TOML list) of
# UNTIL seconds, pictures off, a checkpoint every 0.1 s, on the base scene scene.toml beside it.
sweep_file() {
    cat >"$1" <<EOF_SWEEP
scene = "scene.toml"
seeds = $3
until = $2
stats_from = 0.3
# A checkpoint every 0.1 s: its first one shows a test that a run is under way.
set = ["movie.enabled=false", "snapshots.times=[]", "dump.enabled=false", "checkpoint.interval=0.1"]
[[vary]]
key = "channel.width"
values = [{ reduced = 20 }, { reduced = 30 }]
EOF_SWEEP
}

# small_sweep DIR UNTIL: DIR/scene.toml (a copy of $scene) and DIR/s.toml, the sweep_file of seeds
# 1 and 2 (4 runs); sets runs to the names of their folders.
small_sweep() {
    cp "$scene" "$1/scene.toml"
    sweep_file "$1/s.toml" "$2" "[1, 2]"
    runs=(000_width-reduced20_seed1 001_width-reduced20_seed2 002_width-reduced30_seed1 003_width-reduced30_seed2)
}

# same_runs WHAT DIR_A DIR_B: the run folders of two sweeps are the same bits (sweep.csv,
# timeseries.csv, state.csv, exits.csv; summary.json but for its timings).
same_runs() {
    cmp -s "$2/sweep.csv" "$3/sweep.csv" || { err "$1: sweep.csv differs from the local sweep's"; diff "$2/sweep.csv" "$3/sweep.csv"; }
    for r in "${runs[@]}"; do
        for f in timeseries.csv state.csv exits.csv; do
            cmp -s "$2/$r/$f" "$3/$r/$f" || err "$1: $r/$f differs from the local sweep's"
        done
        python3 - "$2/$r/summary.json" "$3/$r/summary.json" <<'PY' || err "$1: $r/summary.json differs from the local sweep's"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for s in (a, b):
    for k in ("wall_seconds", "cpu_seconds", "capture_seconds", "grain_steps_per_second"):
        s.pop(k)
sys.exit(0 if a == b else 1)
PY
    done
}
