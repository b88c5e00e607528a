#!/usr/bin/python3
"""The window contact number as a count with a gap (issue 16, docs/REPRODUCTION.md), from a run's
dumps, independently of the engine's observables: two grains count as in contact when their centre
distance is below r_i + r_j + gap, as an image-based or tolerance-based count would.

Usage: /usr/bin/python3 scripts/contact_gap.py RUN_DIR FROM_S GAP_D [GAP_D ...]

Reads RUN_DIR/summary.json (the window, the grain diameter d) and every dump
RUN_DIR/dumps/dump_<step>.xyz (extended XYZ, read with ASE) at t >= FROM_S; per dump, the mean
number of grains within r_i + r_j + gap of each grain whose centre lies in the window (grains
outside the window count as partners, walls do not: measure/observables.hpp's definition), then
the mean over the dumps and its standard error (dumps as independent samples: an underestimate if
they are closer than the state's correlation time). GAP_D in units of d.
"""
import json
import math
import os
import sys

import numpy as np
from ase.io import read


def main(argv):
    if len(argv) < 4:
        sys.exit(__doc__)
    run, t_from, gaps = argv[1], float(argv[2]), [float(g) for g in argv[3:]]
    s = json.load(open(os.path.join(run, "summary.json")))
    sc = s["scene"]
    d = sc["grains"]["diameter"]
    w = sc["window"]
    x0, x1 = w["x_center"] - w["width"] / 2, w["x_center"] + w["width"] / 2
    y0, y1 = w["y_bottom"], w["y_bottom"] + w["height"]
    dt = sc["time"]["dt"]
    per_gap = {g: [] for g in gaps}
    dumps = sorted(f for f in os.listdir(os.path.join(run, "dumps")) if f.endswith(".xyz"))
    used = 0
    for f in dumps:
        step = int(f[len("dump_"):-len(".xyz")])
        if step * dt < t_from - 0.5 * dt:
            continue
        a = read(os.path.join(run, "dumps", f), format="extxyz")
        p = a.get_positions()[:, :2]
        r = a.arrays["radius"]
        inside = np.where((p[:, 0] >= x0) & (p[:, 0] < x1) & (p[:, 1] >= y0) & (p[:, 1] < y1))[0]
        if len(inside) == 0:
            continue
        used += 1
        dist = np.hypot(p[inside, None, 0] - p[None, :, 0], p[inside, None, 1] - p[None, :, 1])
        reach = r[inside, None] + r[None, :]
        dist[np.arange(len(inside)), inside] = np.inf  # a grain is not its own partner
        for g in gaps:
            per_gap[g].append(np.mean(np.sum(dist < reach + g * d, axis=1)))
    print("dumps used: %d (t >= %g s)" % (used, t_from))
    print("gap_over_d\tcontacts\tse")
    for g in gaps:
        v = np.array(per_gap[g])
        se = v.std(ddof=1) / math.sqrt(len(v)) if len(v) > 1 else math.nan
        print("%g\t%.3f\t%.3f" % (g, v.mean(), se))


if __name__ == "__main__":
    main(sys.argv)
