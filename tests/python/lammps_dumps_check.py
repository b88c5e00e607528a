#!/usr/bin/env python3
"""Checks the dumps LAMMPS writes from a granflow export (tests/cli_export_lammps.sh):

  lammps_dumps_check.py LAMMPS_DIR GRANFLOW_RUN

- contacts.dump: in every frame each pair appears once, its two atoms exist in grains.dump's frame
  of the same step, they touch (centre distance below the sum of the radii), and the pair's
  x_i - x_j, y_i - y_j (compute pair/local p10 p11) equal those of the two ids' positions, so the
  ids (compute property/local) and the forces (compute pair/local) of a row belong to one pair;
  the normal force on i points from j to i;
- grains.dump's masses equal granflow's for the ids both runs end with (granflow's state.csv:
  id + 1 in LAMMPS), so the data file's densities give granflow's masses.
Exit 1 with a message on the first failure.
"""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lammps_text import frames  # noqa: E402


def fail(msg):
    print("lammps_dumps_check: " + msg)
    sys.exit(1)


def main(ldir, gdir):
    grains = {step: {int(r[0]): dict(zip(cols, r)) for r in rows}
              for _, step, cols, rows in frames(os.path.join(ldir, "grains.dump"))}
    pairs_seen = 0
    for _, step, cols, rows in frames(os.path.join(ldir, "contacts.dump")):
        g = grains.get(step)
        if g is None:
            fail("contacts.dump step %d has no grains.dump frame" % step)
        seen = set()
        for r in rows:
            i, j = int(r[0]), int(r[1])
            key = (min(i, j), max(i, j))
            if key in seen:
                fail("step %d: pair %s listed twice" % (step, key))
            seen.add(key)
            if i not in g or j not in g:
                fail("step %d: pair %d %d not in grains.dump" % (step, i, j))
            dx, dy = g[i]["x"] - g[j]["x"], g[i]["y"] - g[j]["y"]
            # The dumps print 10 significant digits: positions to ~1e-11 m.
            if abs(dx - r[6]) > 1e-9 or abs(dy - r[7]) > 1e-9:
                fail("step %d: pair %d %d: x_i - x_j = %g, %g but the row says %g, %g"
                     % (step, i, j, dx, dy, r[6], r[7]))
            dist = math.hypot(dx, dy)
            # Touching within the dumps' precision (10 digits: 1e-11 m on 0.1 m coordinates).
            if dist >= g[i]["radius"] + g[j]["radius"] + 1e-10:
                fail("step %d: pair %d %d does not touch: distance %.12g, radii %.12g"
                     % (step, i, j, dist, g[i]["radius"] + g[j]["radius"]))
            if r[2] * dx + r[3] * dy < 0:
                fail("step %d: pair %d %d: the normal force on i points towards j" % (step, i, j))
        pairs_seen += len(rows)
    if pairs_seen == 0:
        fail("no contacts in contacts.dump")
    last = grains[max(grains)]
    masses = 0
    with open(os.path.join(gdir, "state.csv")) as f:
        for row in csv.DictReader(f):
            lid = int(row["id"]) + 1
            if lid in last:
                m = float(row["m"])
                if abs(last[lid]["mass"] / m - 1) > 1e-9:
                    fail("grain %d: LAMMPS mass %g, granflow %g" % (lid, last[lid]["mass"], m))
                masses += 1
    if masses == 0:
        fail("no grain in both runs' final states")
    print("lammps_dumps_check: %d contact rows consistent, %d masses equal" % (pairs_seen, masses))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
