# Shared by tests/cli_sweep_mpi.sh and tests/cli_sweep_slurm.sh (sourced): the small sweep both
# run and the comparison of two sweeps' run folders. Needs $scene and an err() function.

# small_sweep DIR UNTIL: DIR/scene.toml (a copy of $scene) and DIR/s.toml, a sweep of 4 runs
# (widths 20 and 30 d, seeds 1 and 2) of UNTIL seconds with a checkpoint every 0.1 s; sets runs
# to the names of their folders.
small_sweep() {
    cp "$scene" "$1/scene.toml"
    cat >"$1/s.toml" <<EOF_SWEEP
scene = "scene.toml"
seeds = [1, 2]
until = $2
stats_from = 0.3
set = ["movie.enabled=false", "snapshots.times=[]", "dump.enabled=false", "checkpoint.interval=0.1"]
[[vary]]
key = "channel.width"
values = [{ reduced = 20 }, { reduced = 30 }]
EOF_SWEEP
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
    for k in ("wall_seconds", "capture_seconds", "grain_steps_per_second"):
        s.pop(k)
sys.exit(0 if a == b else 1)
PY
    done
}
