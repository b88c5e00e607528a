#!/usr/bin/python3
"""The width x opening phase diagram from one or more `granflow sweep` outputs (issue 16).

Usage: /usr/bin/python3 scripts/phase_diagram.py OUT_DIR SWEEP_DIR [SWEEP_DIR ...] [--by T]

Reads every SWEEP_DIR/sweep.csv (columns channel.width_si, channel.opening_si, seed, onset_time,
...), counts per (W, D) the runs whose dense-state onset was found (onset_time not empty; "none"
in older sweeps; with --by T only onsets before T s, which gives the fractions of runs
T + onset.window s long from the same runs, since a run is the same bits up to any time), and writes

  OUT_DIR/phase_points.csv  W/d, D/d, runs, dense, fraction, its binomial standard error
  OUT_DIR/phase_wc.csv      D/d, W_c/d (half the runs dense), its standard error, how found

The critical width W_c(D) is the width at which the fitted probability of turning dense is 1/2:
a logistic model p(W) = 1 / (1 + exp(-(b0 + b1 W))) fitted to the 0/1 outcomes of all runs at
that opening (Newton steps on the score, McCullagh & Nelder, Generalized Linear Models, 2nd ed.,
sec. 4.4, with Firth's bias-reducing penalty, which keeps the fit finite when the outcomes are
separated: logistic_fit), W_c = -b0 / b1, its standard error by the delta method from the inverse
Fisher information (the "LD50" of Finney, Probit Analysis, 3rd ed., ch. 3). When no fit is found
(no dense run, or no dilute one, at that opening) W_c is reported as not bracketed; a fit whose
W_c falls outside the widths swept falls back to the midpoint of the bracketing widths with half
their spacing as the error, and says so.
"""
import csv
import math
import os
import sys

import numpy as np

D_GRAIN = 0.002  # m: the paper's grain diameter (examples/paper_24d.toml); W, D in units of it


def read_runs(dirs, by):
    runs = []
    for d in dirs:
        with open(os.path.join(d, "sweep.csv"), newline="") as f:
            for row in csv.DictReader(f):
                w = float(row["channel.width_si"]) / D_GRAIN
                o = float(row["channel.opening_si"]) / D_GRAIN
                t = row["onset_time"]
                dense = t not in ("", "none") and (by is None or float(t) < by)
                runs.append((round(w, 6), round(o, 6), int(row["seed"]), dense))
    keys = {(w, o, s) for w, o, s, _ in runs}
    if len(keys) != len(runs):
        sys.exit("phase_diagram: the same (W, D, seed) appears twice in the sweeps given")
    return runs


def logistic_fit(w, y):
    """Logistic fit of outcomes y (0/1) at widths w by Firth's penalised maximum likelihood
    (Firth, Biometrika 80, 27 (1993); Heinze & Schemper, Stat. Med. 21, 2409 (2002)): the score
    gets the term h_i (1/2 - p_i), h the diagonal of the hat matrix W^(1/2) X (X'WX)^-1 X' W^(1/2),
    which removes the O(1/n) bias of the estimate and keeps it finite when the outcomes are
    separated (all dilute below some width, all dense above: there the plain maximum-likelihood
    slope is infinite, and with 4 d between widths and 12 seeds that is common). Returns (b, cov),
    cov the inverse Fisher information at the estimate, or None when it does not converge."""
    x = np.column_stack([np.ones_like(w), w - w.mean()])  # centred: a well-conditioned slope
    b = np.zeros(2)
    for _ in range(200):
        p = 1 / (1 + np.exp(-(x @ b)))
        wt = p * (1 - p)
        fisher = x.T @ (x * wt[:, None])
        if np.linalg.cond(fisher) > 1e12:
            return None
        inv = np.linalg.inv(fisher)
        h = wt * np.einsum("ij,jk,ik->i", x, inv, x)
        step = inv @ (x.T @ (y - p + h * (0.5 - p)))
        b += np.clip(step, -5, 5)  # damped far from the optimum
        if np.max(np.abs(step)) < 1e-10:
            m = w.mean()  # back to the uncentred intercept: b0 = b0c - b1 mean(w)
            jac = np.array([[1, -m], [0, 1]])
            return jac @ b, jac @ inv @ jac.T
    return None


def critical_width(w, y):
    fit = logistic_fit(w, y)
    if fit is not None:
        (b0, b1), cov = fit
        if b1 > 0:
            wc = -b0 / b1
            g = np.array([-1 / b1, b0 / b1 ** 2])  # gradient of -b0/b1
            se = math.sqrt(g @ cov @ g)
            if w.min() <= wc <= w.max():
                return wc, se, "logistic fit (Firth)"
    widths = np.unique(w)
    frac = np.array([y[w == u].mean() for u in widths])
    if frac[0] >= 0.5 or frac[-1] < 0.5:
        return math.nan, math.nan, "not bracketed by the widths swept"
    k = int(np.argmax(frac >= 0.5))
    lo, hi = widths[k - 1], widths[k]
    return (lo + hi) / 2, (hi - lo) / 2, "separated: between %g and %g" % (lo, hi)


def main(argv):
    by = None
    if "--by" in argv:
        i = argv.index("--by")
        by = float(argv[i + 1])
        del argv[i:i + 2]
    if len(argv) < 3:
        sys.exit(__doc__)
    out, dirs = argv[1], argv[2:]
    runs = read_runs(dirs, by)
    os.makedirs(out, exist_ok=True)
    points = {}
    for w, o, _, dense in runs:
        points.setdefault((o, w), []).append(dense)
    with open(os.path.join(out, "phase_points.csv"), "w") as f:
        f.write("W_over_d,D_over_d,runs,dense,fraction,std_error\n")
        for (o, w), ys in sorted(points.items()):
            n, k = len(ys), sum(ys)
            p = k / n
            f.write("%g,%g,%d,%d,%.4f,%.4f\n" % (w, o, n, k, p, math.sqrt(p * (1 - p) / n)))
    with open(os.path.join(out, "phase_wc.csv"), "w") as f:
        f.write("D_over_d,Wc_over_d,std_error,method\n")
        for o in sorted({o for o, _ in points}):
            sel = [(w, float(d)) for w, oo, _, d in runs if oo == o]
            w = np.array([s[0] for s in sel])
            y = np.array([s[1] for s in sel])
            wc, se, how = critical_width(w, y)
            f.write("%g,%.3f,%.3f,%s\n" % (o, wc, se, how))
    for name in ("phase_points.csv", "phase_wc.csv"):
        sys.stdout.write(open(os.path.join(out, name)).read())


if __name__ == "__main__":
    main(sys.argv)
