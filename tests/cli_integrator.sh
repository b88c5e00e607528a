#!/usr/bin/env bash
# numerics.integrator = "symplectic_euler" through `granflow run` (docs/SCENE.md): the same logs,
# byte for byte, for 1 and 2 threads (1200 grains, above the 1000 from which a team shares the
# steps; the inflow on), with the portable pair kernel and integrator loops as with AVX-512 (when
# this CPU has it), and for a run resumed from its checkpoint as for the uninterrupted run (the
# key travels with the scene in the checkpoint); and logs that differ from Verlet's (the key
# takes effect). A bad value is refused with exit 2, and so is changing the key on resume.
# Usage: cli_integrator.sh GRANFLOW SCENE
set -u
bin=$1 scene=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
common=(--set fill.kind=lattice --set fill.count=1200 --set movie.enabled=false --set 'snapshots.times=[]'
        --set dump.enabled=false)
eu=(--set numerics.integrator=symplectic_euler)
run() {  # name, then arguments
    local name=$1
    shift
    "$bin" run "$scene" --out "$tmp/$name" "${common[@]}" "$@" >/dev/null 2>"$tmp/err_$name" \
        || { echo "FAIL: run $name"; cat "$tmp/err_$name"; fail=1; }
}
same() {  # two run names
    for f in timeseries.csv state.csv exits.csv; do
        cmp -s "$tmp/$1/$f" "$tmp/$2/$f" || { echo "FAIL: $f differs between $1 and $2"; fail=1; }
    done
}
run e1 --until 0.02 --threads 1 "${eu[@]}"
run e2 --until 0.02 --threads 2 "${eu[@]}"
same e1 e2
GRANFLOW_PAIR_KERNEL=portable "$bin" run "$scene" --out "$tmp/ep" "${common[@]}" --until 0.02 "${eu[@]}" \
    >/dev/null 2>"$tmp/err_ep" || { echo "FAIL: run portable"; cat "$tmp/err_ep"; fail=1; }
same e1 ep
run half --until 0.01 "${eu[@]}"
"$bin" run --resume "$tmp/half/checkpoint.bin" --out "$tmp/resumed" --until 0.02 >/dev/null 2>"$tmp/err_res" \
    || { echo "FAIL: resume"; cat "$tmp/err_res"; fail=1; }
same e1 resumed
grep -q '"integrator" *: *"symplectic_euler"' "$tmp/resumed/summary.json" \
    || { echo "FAIL: the resumed run's summary does not name symplectic_euler"; fail=1; }
# The integrator is physics: a resume may not change it.
"$bin" run --resume "$tmp/half/checkpoint.bin" --out "$tmp/changed" --until 0.02 --set numerics.integrator=verlet \
    >/dev/null 2>"$tmp/err_changed"
rc=$?
[[ $rc -eq 2 ]] || { echo "FAIL: changing numerics.integrator on resume: exit $rc, want 2"; fail=1; }
grep -q 'numerics.integrator cannot be changed on resume' "$tmp/err_changed" \
    || { echo "FAIL: the refusal does not name the key"; cat "$tmp/err_changed"; fail=1; }
run v1 --until 0.02
cmp -s "$tmp/e1/state.csv" "$tmp/v1/state.csv" && { echo "FAIL: Euler's state.csv equals Verlet's"; fail=1; }
"$bin" run "$scene" --out "$tmp/bad" --set numerics.integrator=gear >/dev/null 2>"$tmp/err_bad"
rc=$?
[[ $rc -eq 2 ]] || { echo "FAIL: numerics.integrator=gear exit $rc, want 2"; fail=1; }
grep -q 'numerics.integrator' "$tmp/err_bad" || { echo "FAIL: the error does not name the key"; cat "$tmp/err_bad"; fail=1; }
exit $fail
