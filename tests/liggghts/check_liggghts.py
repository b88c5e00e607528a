#!/usr/bin/python3
"""granflow's trajectory reader against a LIGGGHTS run (tests/liggghts/silo2d.in), with an
independent Python parse and count:
  - in every frame, the ids, types, positions, radii, velocities and spins granflow reads from
    LIGGGHTS's `dump custom` equal the numbers of the text (parsed here with float(): the same
    double, so compared exactly), and the frames come in timestep order;
  - the contacts granflow computes from the geometry (the files carry none) equal a brute-force
    count here of the pairs with centre distance < r_i + r_j;
  - `granflow render` of the whole trajectory writes a movie with one frame per dump (ffprobe).
usage: check_liggghts.py RUN_DIR PROBE GRANFLOW
"""
import glob
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from checks import check, done  # noqa: E402
from lammps_text import frames as dump_frames  # noqa: E402

run_dir, probe, granflow = sys.argv[1:4]


def dump_frame(path):
    """(step, {id: (type, x, y, radius, vx, vy, omegaz)}) of one LIGGGHTS dump custom file."""
    (_, step, cols, rows), = dump_frames(path)
    grains = {}
    for r in rows:
        v = dict(zip(cols, r))
        grains[int(v["id"])] = (int(v["type"]),) + tuple(
            v[c] for c in ("x", "y", "radius", "vx", "vy", "omegaz"))
    return step, grains


files = glob.glob(os.path.join(run_dir, "dump.*.liggghts"))
frames = sorted(dump_frame(f) for f in files)
check(len(frames) >= 5, "LIGGGHTS wrote %d dumps" % len(frames))
out = subprocess.run([probe] + files, capture_output=True, text=True)
check(out.returncode == 0, "probe failed: " + out.stderr)
read = []  # per frame: (step, {id: row}, set of pairs, source)
for line in out.stdout.splitlines():
    f = line.split(",")
    if f[0] == "frame":
        read.append((int(f[1]), {}, set(), f[4]))
    elif f[0] == "g":
        read[-1][1][int(f[1])] = (int(f[2]),) + tuple(float(x) for x in f[3:9])
    elif f[0] == "p":
        read[-1][2].add((int(f[1]), int(f[2])))
check([s for s, *_ in read] == [s for s, _ in frames], "the frames' timesteps in order")
for (step, grains), (rstep, rgrains, pairs, source) in zip(frames, read):
    check(rgrains == grains, "step %d: the grains read differ from the text" % step)
    check(source == "geometry", "step %d: contacts from %s, want geometry" % (step, source))
    ids = sorted(grains)
    want = set()
    for a in range(len(ids)):
        ta, xa, ya, ra = grains[ids[a]][:4]
        for b in range(a + 1, len(ids)):
            _, xb, yb, rb = grains[ids[b]][:4]
            if (xa - xb) ** 2 + (ya - yb) ** 2 < (ra + rb) ** 2:
                want.add((ids[a], ids[b]))
    check(pairs == want, "step %d: %d contact pairs read, %d counted here" %
          (step, len(pairs), len(want)))
    print("step %d: %d grains, %d contacts" % (step, len(grains), len(want)))
check(any(len(p) > 50 for _, _, p, _ in read), "the pile's last frames have contacts")

movie = os.path.join(run_dir, "run.mp4")
r = subprocess.run([granflow, "render", os.path.join(run_dir, "dump.*.liggghts"), "--movie",
                    movie, "--timestep", "5e-7", "--walls", "0,0,0.03,0;0,0,0,0.05;0.03,0,0.03,0.05"],
                   capture_output=True, text=True)
check(r.returncode == 0, "render --movie failed: " + r.stderr)
n = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v",
                    "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", movie],
                   capture_output=True, text=True).stdout.strip()
check(n == str(len(frames)), "the movie has %s frames, want %d" % (n, len(frames)))
done("check_liggghts")
