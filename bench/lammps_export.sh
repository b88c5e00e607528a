#!/usr/bin/env bash
# granflow against LAMMPS running granflow's own export of the same scene (`granflow export
# lammps`, docs/CLUSTER.md "One large simulation"), on 1 rank and on 2 ranks (mpirun -n 2, domain
# decomposition):
#  1. restitution at 1 m/s, grain-grain and grain-wall, the paper's laws
#     (bench/lammps/export/restitution.toml): LAMMPS within 1% of granflow;
#  2. the discharge rate of a flat silo at three openings and of a hopper at two angles
#     (bench/lammps/export/silo.toml, hopper.toml; their viscous tangential law), and of the
#     hopper at both angles with the tangential spring (contact.tangential = "spring", exported as
#     linear_history), SEEDS seeds each: the mean and the seed-to-seed standard deviation of each
#     engine, the difference of the means and its standard error.
#
#   bash bench/lammps_export.sh [SEEDS] [OUT] [CASE ...]   # 3 /tmp/granflow_lammps_export
#
# A CASE is "SHAPE KEY=VALUE [KEY=VALUE ...]" (SHAPE: silo or hopper, the keys --set on both
# engines), e.g. "hopper geometry.angle=45"; without, the list above.
#
# Needs Debian's lammps (lmp) and openmpi-bin (scripts/setup.sh). GRANFLOW=path picks the binary.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
gf=${GRANFLOW:-$root/build/granflow}
seeds=${1:-3}
out=${2:-/tmp/granflow_lammps_export}
shift $(( $# < 2 ? $# : 2 ))
cases=("$@")
if [ ${#cases[@]} = 0 ]; then
    cases=("silo geometry.opening=0.010" "silo geometry.opening=0.014" "silo geometry.opening=0.018"
           "hopper geometry.angle=45" "hopper geometry.angle=60"
           "hopper geometry.angle=45 contact.tangential=\"spring\""
           "hopper geometry.angle=60 contact.tangential=\"spring\"")
fi
here=$root/bench/lammps/export
py=/usr/bin/python3
# Yielding while waiting: on a loaded machine a spinning rank starves the other (3x slower here).
mpirun=(mpirun -n 2 --oversubscribe --bind-to none --mca btl self,vader --mca mpi_yield_when_idle 1)
[ "$(id -u)" = 0 ] && mpirun+=(--allow-run-as-root)
rm -rf "$out"
mkdir -p "$out"

# A scene in both engines: granflow's run in $1.gf, the export run on 1 rank in $1.l1, on 2 in $1.l2.
both() {
    local name=$1 scene=$2
    shift 2
    "$gf" run "$scene" --out "$out/$name.gf" "$@" >/dev/null
    "$gf" export lammps "$scene" --out "$out/$name.l1" "$@" 2>/dev/null >/dev/null
    cp -r "$out/$name.l1" "$out/$name.l2"
    (cd "$out/$name.l1" && lmp -in in.granflow -log log.lammps >/dev/null)
    (cd "$out/$name.l2" && "${mpirun[@]}" lmp -in in.granflow -log log.lammps >/dev/null)
}

echo "== restitution at 1 m/s (the paper's laws; tolerance 1%)"
both rest "$here/restitution.toml"
$py "$here/compare.py" restitution "$out/rest.gf" "$out/rest.l1" "$out/rest.l2" --tol 0.01

echo "== discharge rate, grains/s: least-squares slope of the grains gone over [0.2, 0.5] s (gate at 0.15 s)"
printf '%-30s %-18s %-18s %-18s %s\n' case granflow "LAMMPS 1 rank" "LAMMPS 2 ranks" "difference of means (1, 2 ranks), in standard errors"
for case in "${cases[@]}"; do
    set -- $case
    shape=$1
    shift
    sets=()
    for kv in "$@"; do sets+=(--set "$kv"); done
    # The case's name: the shape, then each key's last part and its value (e.g. hopper-angle45).
    tag=$(printf '%s' "$shape"; for kv in "$@"; do k=${kv%%=*} v=${kv#*=}; printf -- '-%s%s' "${k##*.}" "${v//\"/}"; done)
    for s in $(seq 1 "$seeds"); do
        both "$tag-s$s" "$here/$shape.toml" "${sets[@]}" --set run.seed=$s
    done
    $py - "$out" "$tag" "$seeds" "$here/compare.py" <<'EOF'
import statistics, subprocess, sys
out, tag, seeds, compare = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
def rates(engine):
    runs = ["%s/%s-s%d.%s" % (out, tag, s, engine) for s in range(1, seeds + 1)]
    text = subprocess.check_output([sys.executable, compare, "rate", *runs, "--from", "0.2", "--to", "0.5"])
    return [float(v) for v in text.split()]
r = {e: rates(e) for e in ("gf", "l1", "l2")}
def cell(v):
    sd = statistics.stdev(v) if len(v) > 1 else float("nan")
    return "%.0f +- %.0f" % (statistics.mean(v), sd)
m = {e: statistics.mean(v) for e, v in r.items()}
def se(a, b):  # the standard error of the difference of two means
    return (statistics.variance(r[a]) / len(r[a]) + statistics.variance(r[b]) / len(r[b])) ** 0.5
z = {e: (m[e] - m["gf"]) / se(e, "gf") if seeds > 1 else float("nan") for e in ("l1", "l2")}
print("%-30s %-18s %-18s %-18s %+.1f%%, %+.1f%% (%+.1f, %+.1f)   (each seed: %s)" % (
    tag, cell(r["gf"]), cell(r["l1"]), cell(r["l2"]), 100 * (m["l1"] / m["gf"] - 1),
    100 * (m["l2"] / m["gf"] - 1), z["l1"], z["l2"],
    " / ".join(",".join("%.0f" % x for x in r[e]) for e in ("gf", "l1", "l2"))))
EOF
done
