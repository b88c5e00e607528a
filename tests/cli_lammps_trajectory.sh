#!/usr/bin/env bash
# The trajectory of a LAMMPS run comes back: a channel with inflow and sink
# (tests/lammps/channel_inflow.toml) exported with `granflow export lammps`, run by Debian's lmp,
# then `granflow analyze` and `granflow render --movie` on LAMMPS's dumps with --scene:
#  - analyze's timeseries.csv and summary.json against the dump text itself
#    (tests/python/lammps_trajectory_check.py: per frame the time, grains in the channel, ids
#    inserted and exited, the outflow rate, grains and contacts in the window, the kinetic
#    energy; LAMMPS's own count of grains above the floor; every grain at z = 0);
#  - analyze's means over [0.25, 0.5] s (grains in the channel and the window, the outflow rate)
#    against granflow's own runs of the scene (seeds 1-3), within 4 standard deviations of the
#    difference, from the seed-to-seed spreads measured (below);
#  - the movie: one frame per dumped step (ffprobe).
# Skipped (77) without lmp.
set -u
bin=$1 scene=$2
here=$(cd "$(dirname "$0")" && pwd)
command -v lmp >/dev/null || { echo "lmp not installed (Debian's lammps): skipped"; exit 77; }
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
err() { echo "FAIL $*"; fail=1; }

"$bin" export lammps "$scene" --out "$tmp/l" >/dev/null 2>"$tmp/warn" ||
    { cat "$tmp/warn"; exit 1; }
(cd "$tmp/l" && lmp -in in.granflow -log none >lmp.out 2>&1) || { tail "$tmp/l/lmp.out"; exit 1; }
"$bin" analyze "$tmp/l/grains.dump" --local "$tmp/l/contacts.dump" --scene "$scene" \
    --out "$tmp/an" >"$tmp/an.log" 2>&1 || { err analyze; cat "$tmp/an.log"; }
for f in timeseries.csv summary.json; do [ -s "$tmp/an/$f" ] || err "analyze wrote no $f"; done
grep -q "contacts: from the data in 51 frame" "$tmp/an.log" ||
    { err "contacts not from the dump local"; cat "$tmp/an.log"; }
$py "$here/python/lammps_trajectory_check.py" "$scene" "$tmp/l" "$tmp/an" ||
    err "analyze against the dump text"

# --set on --scene, as the export took it: the window switched off leaves no grain counted in it;
# --set without --scene is bad input (exit 2).
"$bin" analyze "$tmp/l/grains.dump" --scene "$scene" --set window.enabled=false --out "$tmp/an2" \
    >/dev/null 2>&1 || err "analyze --set"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "window_n") c = i }
         NR > 1 && $c != 0 { bad = 1 } END { exit bad || !c }' "$tmp/an2/timeseries.csv" ||
    err "--set window.enabled=false not applied"
"$bin" render "$tmp/l/grains.dump" --set window.enabled=false --out "$tmp/no.png" 2>/dev/null
[ $? = 2 ] && [ ! -e "$tmp/no.png" ] || err "render --set without --scene: not exit 2"

for s in 1 2 3; do
    "$bin" run "$scene" --out "$tmp/gf$s" --set run.seed=$s >/dev/null 2>&1 ||
        err "granflow run seed $s"
done
$py - "$tmp/an/summary.json" "$tmp"/gf{1,2,3}/summary.json <<'PY' || err "means against granflow"
import json, math, sys
# Seed-to-seed standard deviations of each mean over [0.25, 0.5] s (bench/RESULTS.md, "The
# trajectory of a LAMMPS run comes back"): granflow over 12 seeds, LAMMPS over 4 (its spread is
# the larger). A LAMMPS run against the mean of 3 granflow seeds differs by a spread of
# sqrt(sd_lmp^2 + sd_gf^2 / 3); the tolerance is 4 of those (the 4 LAMMPS seeds fell within 1.5).
SD = {"n_channel": (2.1, 4.3), "window_n": (2.0, 4.1), "outflow_rate": (16.1, 15.4)}
lmp = json.load(open(sys.argv[1]))["means"]["values"]
gf = [json.load(open(p))["means"]["values"] for p in sys.argv[2:]]
bad = 0
for key, (sd_gf, sd_lmp) in SD.items():
    mean = sum(g[key] for g in gf) / len(gf)
    tol = 4 * math.sqrt(sd_lmp ** 2 + sd_gf ** 2 / len(gf))
    ok = abs(lmp[key] - mean) <= tol
    print("%-13s LAMMPS %8.2f  granflow (3 seeds) %8.2f  |diff| %6.2f  tolerance %6.2f %s"
          % (key, lmp[key], mean, abs(lmp[key] - mean), tol, "" if ok else "FAIL"))
    bad |= not ok
sys.exit(bad)
PY

"$bin" render "$tmp/l/grains.dump" --local "$tmp/l/contacts.dump" --scene "$scene" \
    --movie "$tmp/m.mp4" --height 240 >"$tmp/render.log" 2>&1 ||
    { err render; cat "$tmp/render.log"; }
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames \
    -of csv=p=0 "$tmp/m.mp4")
steps=$(grep -c "ITEM: TIMESTEP" "$tmp/l/grains.dump")
[ "$steps" = 51 ] || err "grains.dump has $steps frames, want 51 (0 to 0.5 s every output.interval)"
[ "$frames" = "$steps" ] || err "movie has $frames frames, the dump $steps steps"
exit $fail
