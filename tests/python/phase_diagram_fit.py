#!/usr/bin/python3
"""scripts/phase_diagram.py against outcomes drawn from a known model.

1. Outcomes drawn from a logistic p(W) = 1 / (1 + exp(-(W - Wc) / s)) with Wc = 27.3, s = 1.5,
   at W = 18, 22, ..., 34, 40 runs each: the fitted W_c must lie within 3 of its standard errors
   of 27.3 (a 3-sigma band: a correct fit fails it in 0.3% of draws; the draws are seeded, so the
   test is repeatable), and the standard error must be near the Fisher-information value computed
   here independently (within 30%: the estimate's own scatter at 200 outcomes).
2. Separated outcomes (all dilute up to 26, all dense from 30): Firth's fit stays finite, W_c in (26, 30).
3. --by: an onset after the cut counts as dilute.
"""
import csv
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check, done  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
script = os.path.join(here, "..", "..", "scripts", "phase_diagram.py")



def write_sweep(d, rows):
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "sweep.csv"), "w") as f:
        f.write("channel.width,channel.width_si,channel.opening,channel.opening_si,seed,folder,onset_time\n")
        for w, o, seed, t in rows:
            f.write('"{ reduced = %g }",%r,"{ reduced = %g }",%r,%d,x,%s\n' % (w, w * 0.002, o, o * 0.002, seed, t))


def wc_rows(out):
    with open(os.path.join(out, "phase_wc.csv")) as f:
        return list(csv.DictReader(f))


with tempfile.TemporaryDirectory() as tmp:
    rng = np.random.default_rng(7)
    wc, s = 27.3, 1.5
    widths = [18, 22, 26, 30, 34]
    rows, seed = [], 0
    for w in widths:
        p = 1 / (1 + math.exp(-(w - wc) / s))
        for _ in range(40):
            seed += 1
            rows.append((w, 9.5, seed, "2.5" if rng.random() < p else "none"))
    write_sweep(os.path.join(tmp, "a"), rows)
    subprocess.run([sys.executable, script, os.path.join(tmp, "outa"), os.path.join(tmp, "a")], check=True,
                   stdout=subprocess.DEVNULL)
    r = wc_rows(os.path.join(tmp, "outa"))[0]
    got, se = float(r["Wc_over_d"]), float(r["std_error"])
    check(r["method"] == "logistic fit (Firth)", "logistic case fitted: %s" % r["method"])
    print("logistic: W_c %.3f +- %.3f (true %.1f)" % (got, se, wc)); check(abs(got - wc) < 3 * se, "W_c %.3f +- %.3f against %.1f" % (got, se, wc))
    # Independent standard error at the true parameters: Fisher information of the logistic model
    # I = sum n p (1 - p) [1, W; W, W^2] in (b0, b1) with b1 = 1/s, b0 = -Wc/s; var(Wc) by the
    # delta method with gradient (-1/b1, b0/b1^2).
    b1, b0 = 1 / s, -wc / s
    info = np.zeros((2, 2))
    for w in widths:
        p = 1 / (1 + math.exp(-(b0 + b1 * w)))
        info += 40 * p * (1 - p) * np.array([[1, w], [w, w * w]])
    g = np.array([-1 / b1, b0 / b1 ** 2])
    se_ref = math.sqrt(g @ np.linalg.inv(info) @ g)
    check(abs(se - se_ref) < 0.3 * se_ref, "SE %.3f against the Fisher value %.3f" % (se, se_ref))

    rows = [(w, 7.5, k, "none" if w <= 26 else "3.0") for w in widths for k in range(12)]
    write_sweep(os.path.join(tmp, "b"), rows)
    subprocess.run([sys.executable, script, os.path.join(tmp, "outb"), os.path.join(tmp, "b")], check=True,
                   stdout=subprocess.DEVNULL)
    r = wc_rows(os.path.join(tmp, "outb"))[0]
    # Firth's penalty keeps the fit finite; separated outcomes only bracket W_c, in (26, 30).
    check(r["method"] == "logistic fit (Firth)" and 26 < float(r["Wc_over_d"]) < 30
          and 0 < float(r["std_error"]) < 4, "separated case: %s" % r)

    rows = [(w, 9.5, k, "6.0") for w in (30, 34) for k in range(4)]
    write_sweep(os.path.join(tmp, "c"), rows)
    subprocess.run([sys.executable, script, os.path.join(tmp, "outc"), os.path.join(tmp, "c"), "--by", "4.5"],
                   check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(tmp, "outc", "phase_points.csv")) as f:
        pts = list(csv.DictReader(f))
    check(all(p["dense"] == "0" for p in pts), "--by 4.5: onsets at 6 s counted dense: %s" % pts)

done("phase diagram fit")
