#!/usr/bin/env python3
"""`granflow analyze` on a LAMMPS run of a granflow export, checked from the dump text itself.

  lammps_trajectory_check.py SCENE.toml LAMMPS_DIR ANALYZE_DIR

Reads LAMMPS_DIR/grains.dump, contacts.dump and counts.txt with the standard library only and
computes per frame what a run's timeseries row holds (docs/SCENE.md, docs/TRAJECTORIES.md):
  - t: the frame's ITEM: TIME;
  - n_channel: grains with y >= 0 (the floor), also against LAMMPS's own count (counts.txt);
  - n_inserted: the ids seen so far; n_exited: the ids seen before that are gone or whose centre
    is below the sink line (y < -sink.depth), each once; outflow_rate: the exits since the latest
    frame at or before t - output.outflow_window (0.1 s), over that time;
  - window_n: centres in [x_c - w/2, x_c + w/2) x [y_b, y_b + h) (window defaults: above the
    opening, x_c = W / 2, y_b = 0); window_contacts: the window grains' contact partners from the
    dump local (each row a touching pair) over window_n;
  - kinetic_energy: sum of m v^2 / 2 + I w^2 / 2 with the scene's shape rule (bead: I = 2/5 m r^2,
    disk: m r^2 / 2).
and every grain at z = 0 (a 2D run). Counts must equal analyze's timeseries.csv exactly, the
energy and contact number to 1e-9 relative (the same numbers summed in another order), one row
per dump frame. Exit 1 naming each difference.
"""
import csv
import json
import os
import sys
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check, done  # noqa: E402
from lammps_text import frames  # noqa: E402


def close(a, b, rel=1e-9):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def main(scene_path, ldir, adir):
    scene = tomllib.load(open(scene_path, "rb"))
    width = scene["channel"]["width"]
    win_w, win_h = scene["window"]["width"], scene["window"]["height"]
    x0, x1, y0, y1 = width / 2 - win_w / 2, width / 2 + win_w / 2, 0.0, win_h
    sink_y = -scene["sink"]["depth"]
    bead = scene["grains"].get("shape", "disk") == "bead"

    grains = frames(os.path.join(ldir, "grains.dump"))
    pairs = {step: rows for _, step, _, rows in frames(os.path.join(ldir, "contacts.dump"))}
    counts = [list(map(float, line.split())) for line in open(os.path.join(ldir, "counts.txt"))
              if not line.startswith("#")]
    rows = list(csv.DictReader(open(os.path.join(adir, "timeseries.csv"))))
    summary = json.load(open(os.path.join(adir, "summary.json")))
    check(len(rows) == len(grains) == summary["frames"],
          "%d timeseries rows, %d dump frames, summary frames %s"
          % (len(rows), len(grains), summary["frames"]))
    check(len(counts) == len(grains), "counts.txt has %d lines for %d frames"
          % (len(counts), len(grains)))

    span_max = scene.get("output", {}).get("outflow_window", 0.1)
    seen, present, exited, history = set(), set(), set(), []
    for k, (t, step, cols, data) in enumerate(grains):
        c = {name: i for i, name in enumerate(cols)}
        g = {int(r[c["id"]]): r for r in data}
        check(t is not None, "frame %d (step %d) has no ITEM: TIME" % (k, step))
        bad_z = [i for i, r in g.items() if r[c["z"]] != 0]
        check(not bad_z, "step %d: %d grains off z = 0 (ids %s...)" % (step, len(bad_z), bad_z[:3]))
        now = set(g)
        for i, r in g.items():
            if i not in seen:
                seen.add(i)
            if r[c["y"]] < sink_y:
                exited.add(i)
        exited |= present - now
        present = now
        # The outflow rate at the frames' resolution: the exits since the latest frame at or
        # before t - span (the first frame when none is) over that time (docs/TRAJECTORIES.md).
        history.append((t, len(exited)))
        span = min(span_max, t)
        start = [h for h in history if h[0] <= t - span + 1e-9 * span] or history[:1]
        t0, n0 = start[-1]
        rate = (len(exited) - n0) / (t - t0) if t > t0 else 0.0
        inside = {i for i, r in g.items()
                  if x0 <= r[c["x"]] < x1 and y0 <= r[c["y"]] < y1}
        partners = sum((int(p[0]) in inside) + (int(p[1]) in inside) for p in pairs.get(step, []))
        ke = 0.0
        for r in g.values():
            m, rad = r[c["mass"]], r[c["radius"]]
            inertia = (0.4 if bead else 0.5) * m * rad * rad
            ke += (0.5 * m * (r[c["vx"]] ** 2 + r[c["vy"]] ** 2)
                   + 0.5 * inertia * r[c["omegaz"]] ** 2)
        want = {"n_channel": sum(r[c["y"]] >= 0 for r in g.values()),
                "n_inserted": len(seen), "n_exited": len(exited), "window_n": len(inside)}
        if k >= len(rows):
            break
        row = rows[k]
        check(t is not None and close(float(row["t"]), t, 1e-12),
              "row %d: t %s, the frame's time %s" % (k, row["t"], t))
        for name, v in want.items():
            check(int(float(row[name])) == v,
                  "t = %s: %s %s, from the dump %d" % (row["t"], name, row[name], v))
        check(int(counts[k][2]) == want["n_channel"],
              "t = %s: LAMMPS's counts.txt has %d grains above the floor, the dump %d"
              % (row["t"], counts[k][2], want["n_channel"]))
        check(close(float(row["outflow_rate"]), rate),
              "t = %s: outflow_rate %s, from the dump %.17g"
              % (row["t"], row["outflow_rate"], rate))
        check(close(float(row["kinetic_energy"]), ke),
              "t = %s: kinetic_energy %s, from the dump %.17g"
              % (row["t"], row["kinetic_energy"], ke))
        if inside:
            check(close(float(row["window_contacts"]), partners / len(inside)),
                  "t = %s: window_contacts %s, from the dump local %.17g"
                  % (row["t"], row["window_contacts"], partners / len(inside)))
    check(summary["inserted"] == len(seen) and summary["exited"] == len(exited),
          "summary inserted %s exited %s, from the dumps %d %d"
          % (summary["inserted"], summary["exited"], len(seen), len(exited)))
    moving = sum(int(float(r["window_n"])) > 0 for r in rows)
    check(moving >= len(rows) // 2,
          "grains in the window in only %d of %d rows" % (moving, len(rows)))
    done("lammps_trajectory_check")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
