#!/usr/bin/env bash
# Throughput of granflow against LAMMPS (Debian's lmp, GRANULAR package) on the fixed benchmark
# states bench/states/A.csv (dense) and B.csv (dilute) (issue 7), per core and on two cores.
#
# Usage: bench/compare_lammps.sh [--law viscous|spring] [--threads LIST] [--choices LIST]
#                                [REPEATS] [STEPS] [WARMUP]
#        (defaults: viscous, 1, double, 5, 5000, 500)
#
# --law: viscous (the default): granflow's bench/bench_X.toml (the paper's viscous tangential law)
# against model.lmp's pair_style granular deck (tangential linear_nohistory); spring: granflow's
# bench/bench_X_spring.toml (contact.tangential = "spring", Cundall-Strack with history) against
# gran/hertz/history with its shear spring k_t = 2/7 k_n and the walls' linear_history (model.lmp,
# -var pair spring): both spring laws with history.
# --threads: the thread counts, a comma-separated list of 1 and 2: granflow's bench_throughput
# --threads T (OMP_NUM_THREADS=T) and LAMMPS on T MPI ranks (mpirun -n T); one thread pinned to
# the last CPU, two on the whole machine. The ratios per core are those of one thread; the
# speed-ups of two threads are each code's own, one thread over two.
# --choices: granflow's numerics choices to time (docs/ACCURACY.md "Numerics choices"), a
# comma-separated list of double, fma, mixed, mixed+fma (numerics.precision and numerics.fma,
# passed to bench_throughput as --set); each is run in every repeat beside LAMMPS, in the order
# given, and reported with its ratio to LAMMPS. Without it, the default (double) alone. (The
# spring has double and mixed, not fma: the scene reader refuses fma with it.)
#
# Each repeat runs, in turn, granflow's bench_throughput and LAMMPS's bench/lammps/in.granflow_state
# on A, then both on B, each thread count in turn, so that the two codes see the same machine load;
# one thread of both is pinned to the same CPU (the last one): this VM's two vCPUs differ in speed
# by up to 30% at times (bench/threads.sh), and an unpinned run would land on either. Each run is
# WARMUP steps untimed, then STEPS steps timed. Printed: the load average before and after, the
# median over the repeats of granflow's ns per grain-step, of LAMMPS's loop time and of each row
# of its timing breakdown in ns per atom-step (atoms: the mean of the counts before and after the
# timed run), the ratios LAMMPS / granflow of the medians, and the median of each repeat's own
# ratio (its two runs back to back: the estimate that the machine's drift between repeats does
# not move).
# bench/lammps/README.md says how the LAMMPS deck maps granflow's model and what differs.
# With --law spring and LIGGGHTS installed (Debian's liggghts, binary `liggghts`; skipped with a
# note when it is not), LIGGGHTS runs too, as a second peer, after LAMMPS in each repeat, on the
# same states and thread counts: bench/liggghts/in.granflow_state, its gran model hertz tangential
# history, the closest model its styles offer (bench/liggghts/README.md says what differs). Its
# log has no CPU-use line: its columns are wall time only.
# Installs lammps with apt-get (as root) when lmp is missing. Needs python3 (standard library).
set -euo pipefail
cd "$(dirname "$0")/.."
choices=double law=viscous threads=1
while [ $# -gt 0 ]; do
    case "$1" in
        --choices) choices=${2:?--choices needs a list: double,fma,mixed,mixed+fma}; shift 2 ;;
        --law) law=${2:?--law needs viscous or spring}; shift 2 ;;
        --threads) threads=${2:?--threads needs a list of 1 and 2}; shift 2 ;;
        *) break ;;
    esac
done
case "$law" in
    viscous) scene_of() { echo "bench/bench_$1.toml"; }; lmp_pair=granular ;;
    spring) scene_of() { echo "bench/bench_$1_spring.toml"; }; lmp_pair=spring ;;
    *) echo "compare_lammps.sh: unknown law '$law' (viscous, spring)" >&2; exit 2 ;;
esac
IFS=, read -r -a choice_list <<<"$choices"
IFS=, read -r -a thread_list <<<"$threads"
for t in "${thread_list[@]}"; do
    case "$t" in 1 | 2) ;; *) echo "compare_lammps.sh: --threads takes 1 and 2, not '$t'" >&2; exit 2 ;; esac
done
liggghts=0
if [ "$law" = spring ]; then
    if command -v liggghts >/dev/null 2>&1; then
        liggghts=1
    else
        echo "compare_lammps.sh: liggghts not found (apt-get install liggghts): LIGGGHTS skipped" >&2
    fi
fi
mpirun=(mpirun -n 2 --oversubscribe --bind-to none --mca btl self,vader --mca mpi_yield_when_idle 1)
[ "$(id -u)" = 0 ] && mpirun+=(--allow-run-as-root)
choice_sets() {  # the --set arguments of one choice
    case "$1" in
        double) echo "--set numerics.precision=double --set numerics.fma=false" ;;
        fma) echo "--set numerics.precision=double --set numerics.fma=true" ;;
        mixed) echo "--set numerics.precision=mixed --set numerics.fma=false" ;;
        mixed+fma) echo "--set numerics.precision=mixed --set numerics.fma=true" ;;
        *) echo "compare_lammps.sh: unknown choice '$1' (double, fma, mixed, mixed+fma)" >&2; exit 2 ;;
    esac
}
for c in "${choice_list[@]}"; do choice_sets "$c" >/dev/null; done
repeats=${1:-5}
steps=${2:-5000}
warmup=${3:-500}
ncpu="$(nproc) (nproc --all $(nproc --all))"   # before OMP_NUM_THREADS, which nproc obeys
cpu=$(($(nproc) - 1))      # the last CPU this process may use
export OMP_NUM_THREADS=1   # both codes single-threaded

if ! command -v lmp >/dev/null 2>&1; then
    echo "lmp not found: installing Debian's lammps" >&2
    if [ "$(id -u)" -ne 0 ]; then
        echo "compare_lammps.sh: need root to apt-get install lammps (or install it yourself)" >&2
        exit 2
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y lammps >/dev/null 2>&1 || { apt-get update >/dev/null && apt-get install -y lammps >/dev/null; }
fi
if [ ! -x build/bench_throughput ]; then
    echo "build/bench_throughput not found: building" >&2
    bash scripts/build.sh >/dev/null
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for s in A B; do
    python3 bench/lammps/state_to_data.py "bench/states/$s.csv" "$tmp/$s.data" 2>/dev/null
done

echo "== granflow vs LAMMPS throughput, $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "nproc: $ncpu"
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
echo "granflow: build/bench_throughput built $(date -u -r build/bench_throughput '+%Y-%m-%d %H:%M UTC'), working tree $(git describe --always --dirty --abbrev=12 2>/dev/null || echo unknown)"
echo "lammps: $(lmp -h 2>/dev/null | grep -m1 'Simulator - ' | sed 's/.*Simulator - //') (Debian lammps $(dpkg-query -W -f='${Version}' lammps 2>/dev/null || echo '?')), plain lmp, 1 MPI task"
echo "law: $law (granflow $(scene_of A), $(scene_of B); LAMMPS model.lmp -var pair $lmp_pair)"
echo "runs: $repeats repeats x {A, B} x threads {$threads} x {granflow ($choices), LAMMPS}, $warmup warm-up + $steps timed steps each; one thread: OMP_NUM_THREADS=1, both pinned to CPU $cpu; two: the whole machine, LAMMPS on 2 MPI ranks"
[ "$liggghts" = 1 ] && echo "liggghts: $(dpkg-query -W -f='${Version}' liggghts 2>/dev/null || echo '?') (Debian liggghts), bench/liggghts/in.granflow_state"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
lmp -in bench/lammps/in.check_restitution -var here bench/lammps -log none -screen "$tmp/check.txt" \
    -nocite >/dev/null
sed -n 's/^CHECK /lammps model check: /p' "$tmp/check.txt"
echo

for ((r = 1; r <= repeats; r++)); do
    for s in A B; do
        for t in "${thread_list[@]}"; do
            if [ "$t" = 1 ]; then pin=(taskset -c "$cpu"); lmp_run=(lmp); else pin=(); lmp_run=("${mpirun[@]}" lmp); fi
            for c in "${choice_list[@]}"; do
                # shellcheck disable=SC2046  # the choice's --set words
                OMP_NUM_THREADS=$t "${pin[@]}" ./build/bench_throughput "$(scene_of $s)" --steps "$steps" \
                    --warmup "$warmup" --threads "$t" $(choice_sets "$c") >"$tmp/gf_${s}_${c}_t${t}_$r.txt"
            done
            "${pin[@]}" "${lmp_run[@]}" -in bench/lammps/in.granflow_state -var here bench/lammps \
                -var data "$tmp/$s.data" -var pair "$lmp_pair" -var steps "$steps" -var warmup "$warmup" \
                -log "$tmp/lmp_${s}_t${t}_$r.log" -screen none -nocite >/dev/null
            if [ "$liggghts" = 1 ]; then
                lig_run=(liggghts)
                [ "$t" = 2 ] && lig_run=("${mpirun[@]}" liggghts)
                OMP_NUM_THREADS=1 "${pin[@]}" "${lig_run[@]}" -in bench/liggghts/in.granflow_state \
                    -var data "$tmp/$s.data" -var steps "$steps" -var warmup "$warmup" \
                    -log "$tmp/lig_${s}_t${t}_$r.log" -screen none >/dev/null
            fi
        done
    done
    echo "repeat $r/$repeats done" >&2
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$tmp" "$repeats" "$steps" "$choices" "$threads" "$liggghts" <<'PY'
import re, statistics, sys
tmp, repeats, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
choices = sys.argv[4].split(",")
threads = sys.argv[5].split(",")
with_liggghts = sys.argv[6] == "1"

def liggghts(path):
    # LIGGGHTS 3.8 writes the older timing lines: "Pair  time (%) = SECONDS (PERCENT)".
    text = open(path).read()
    before = int(re.findall(r"^GF atoms_before (\d+)", text, re.M)[-1])
    after = int(re.findall(r"^GF atoms_after (\d+)", text, re.M)[-1])
    loop = float(re.findall(r"^Loop time of ([0-9.eE+-]+) on", text, re.M)[-1])
    pair = float(re.findall(r"^Pair\s+time \(%\) = ([0-9.eE+-]+)", text, re.M)[-1])
    atom_steps = steps * (before + after) / 2
    return {"loop": 1e9 * loop / atom_steps, "Pair": 1e9 * pair / atom_steps, "atoms": after}
med = statistics.median
rows = ["Pair", "Neigh", "Comm", "Output", "Modify", "Other"]

def granflow(path):
    text = open(path).read()
    m = re.search(r"grains (\d+).*ns_per_grain_step ([0-9.eE+-]+)", text)
    c = re.search(r"seconds ([0-9.eE+-]+) .*cpu_seconds ([0-9.eE+-]+)", text)
    if not m or not c:
        sys.exit(f"cannot read granflow's result in {path}")
    # (ns per grain-step of wall time, grains, the same of CPU time: wall scaled by cpu / wall)
    return float(m.group(2)), int(m.group(1)), float(m.group(2)) * float(c.group(2)) / float(c.group(1))

def lammps(path):
    text = open(path).read()
    before = int(re.findall(r"^GF atoms_before (\d+)", text, re.M)[-1])
    after = int(re.findall(r"^GF atoms_after (\d+)", text, re.M)[-1])
    loop = float(re.findall(r"^Loop time of ([0-9.eE+-]+) on", text, re.M)[-1])
    table = text[text.rindex("MPI task timing breakdown"):]
    sec = {}
    for name in rows:
        # Section |  min time  |  avg time  |  max time  |%varavg| %total  ("Other" has avg only)
        m = re.search(rf"^{name}\s*\|([^\n]*)", table, re.M)
        cols = [c.strip() for c in m.group(1).split("|")]
        sec[name] = float(cols[1])
    builds = int(re.findall(r"^Neighbor list builds = (\d+)", text, re.M)[-1])
    # "NN.N% CPU use with 1 MPI tasks": the loop's CPU time over its wall time.
    cpu_use = float(re.findall(r"^([0-9.]+)% CPU use", text, re.M)[-1]) / 100
    atom_steps = steps * (before + after) / 2
    return {"loop": 1e9 * loop / atom_steps, "loop_cpu": 1e9 * loop * cpu_use / atom_steps,
            "atoms": after, "builds": builds,
            **{k: 1e9 * v / atom_steps for k, v in sec.items()}}

summary = []
lig = {}
pairwise, lig_pairwise = {}, {}
for s in "AB":
    for t in threads:
        lm = [lammps(f"{tmp}/lmp_{s}_t{t}_{r}.log") for r in range(1, repeats + 1)]
        lt = med(x["loop"] for x in lm)
        lc = med(x["loop_cpu"] for x in lm)
        lp = med(x["Pair"] for x in lm)
        gfs = {c: [granflow(f"{tmp}/gf_{s}_{c}_t{t}_{r}.txt") for r in range(1, repeats + 1)]
               for c in choices}
        print(f"state {s}, {t} thread(s): granflow {gfs[choices[0]][-1][1]} grains, LAMMPS {lm[-1]['atoms']} atoms at the end")
        for c, gf in gfs.items():
            print(f"  granflow ({c}) ns/grain-step, each run, wall: " + " ".join(f"{x[0]:.1f}" for x in gf) +
                  "; CPU: " + " ".join(f"{x[2]:.1f}" for x in gf))
        print(f"  LAMMPS   ns/atom-step (loop), each run, wall: " + " ".join(f"{x['loop']:.1f}" for x in lm) +
              "; CPU: " + " ".join(f"{x['loop_cpu']:.1f}" for x in lm))
        print(f"  LAMMPS timing breakdown, median ns/atom-step: " +
              "  ".join(f"{k} {med(x[k] for x in lm):.1f}" for k in rows) +
              f"  (neighbour builds {lm[-1]['builds']})")
        for c, gf in gfs.items():
            summary.append((s, t, c, med(x[0] for x in gf), min(x[0] for x in gf), max(x[0] for x in gf),
                            lt, lp, med(x[2] for x in gf), lc))
            # Each repeat's ratio of its own two runs (back to back, so the machine's drift between
            # repeats cancels): wall and CPU.
            pairwise[(s, t, c)] = ([l["loop"] / g[0] for l, g in zip(lm, gf)],
                                   [l["loop_cpu"] / g[2] for l, g in zip(lm, gf)])
        if with_liggghts:
            lg = [liggghts(f"{tmp}/lig_{s}_t{t}_{r}.log") for r in range(1, repeats + 1)]
            lig[(s, t)] = (med(x["loop"] for x in lg), med(x["Pair"] for x in lg))
            for c, gf in gfs.items():
                lig_pairwise[(s, t, c)] = [l["loop"] / g[0] for l, g in zip(lg, gf)]
            print(f"  LIGGGHTS ns/atom-step (loop), each run, wall: " + " ".join(f"{x['loop']:.1f}" for x in lg) +
                  f"; Pair median {lig[(s, t)][1]:.1f}; {lg[-1]['atoms']} atoms at the end")
        print()

# Wall time counts the other processes' turns on a shared machine; CPU time (granflow's
# cpu_seconds, LAMMPS's loop time times its "% CPU use") does not: on a loaded machine compare the
# CPU columns. (With two threads or ranks the wall time is the one to compare: a thread or rank
# that waits spins or sleeps, so the CPU time is not the cost.)
print("median ns per grain-step (atom-step)   granflow wall (min-max)   LAMMPS total   LAMMPS pair   total/granflow   pair/granflow   granflow CPU   LAMMPS CPU   CPU ratio")
for s, t, c, g, gmin, gmax, lt, lp, gc, lc in summary:
    label = f"state {s} {c} {t}t"
    print(f"{label:<38} {g:8.1f} ({gmin:.1f}-{gmax:.1f})   {lt:12.1f}   {lp:11.1f}   {lt / g:14.2f}   {lp / g:13.2f}"
          f"   {gc:12.1f}   {lc:10.1f}   {lc / gc:9.2f}")
if with_liggghts:
    print()
    print("LIGGGHTS, median wall ns per atom-step   total   pair   total/granflow (per choice)")
    for s, t, c, g, gmin, gmax, lt, lp, gc, lc in summary:
        lt2, lp2 = lig[(s, t)]
        print(f"state {s} {c} {t}t{'':<22} {lt2:7.1f} {lp2:6.1f}   {lt2 / g:8.2f}")
print()
print("per repeat, LAMMPS / granflow of the repeat's own runs: median (min-max), wall; CPU" +
      ("; LIGGGHTS / granflow, wall" if with_liggghts else ""))
for (s, t, c), (w, cpu) in pairwise.items():
    line = f"state {s} {c} {t}t{'':<22} {med(w):6.2f} ({min(w):.2f}-{max(w):.2f});  {med(cpu):6.2f} ({min(cpu):.2f}-{max(cpu):.2f})"
    if with_liggghts:
        lw = lig_pairwise[(s, t, c)]
        line += f";  {med(lw):6.2f} ({min(lw):.2f}-{max(lw):.2f})"
    print(line)
if "1" in threads and "2" in threads:
    print()
    print("two-thread speed-up (median wall, one thread / two)   granflow   LAMMPS")
    by = {(s, t, c): (g, lt) for s, t, c, g, gmin, gmax, lt, lp, gc, lc in summary}
    for s in "AB":
        for c in choices:
            g1, l1 = by[(s, "1", c)]
            g2, l2 = by[(s, "2", c)]
            line = f"state {s} {c:<44} {g1 / g2:8.2f}   {l1 / l2:6.2f}"
            if with_liggghts:
                line += f"   LIGGGHTS {lig[(s, '1')][0] / lig[(s, '2')][0]:.2f}"
            print(line)
PY
