#!/usr/bin/python3
"""scripts/avalanches.py against avalanche sizes drawn from known laws (seeded, so repeatable).

1. Geometric sizes P(S = s) = (1 - q) q^(s - 1), q = 0.95 (mean 20), 2 runs x 400: the mean
   within 3 standard errors of 20, its standard error within 10% of sqrt(var / n) computed here
   from the law (var = q / (1 - q)^2), the tail's q within 3 of its standard errors of 0.95 (the
   geometric MLE's SE, sqrt(q (1 - q)^2 / n_tail), Fisher information), and the KS test does not
   reject (p > 0.01: a correct law fails it in 1% of draws at most, conservative since q is fitted).
2. Uniform sizes on 20..40 (no exponential tail), 800 of them: the KS test rejects (p < 0.01), and
   the coefficient of variation is that of the uniform law (sd/mean = 6.06/30 = 0.20), not 1.
3. Only "full" avalanches count: "first" and "cut" rows in the files are left out.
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

script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "avalanches.py")



def make(d, case_sizes):
    os.makedirs(d)
    with open(os.path.join(d, "sweep.csv"), "w") as f:
        f.write("geometry.opening,geometry.opening_si,seed,folder,onset_time\n")
        for k, (case, sizes) in enumerate(case_sizes):
            folder = "%03d_run" % k
            os.makedirs(os.path.join(d, folder))
            f.write('"%s",0.005,%d,%s,none\n' % (case, k + 1, folder))
            with open(os.path.join(d, folder, "avalanches.csv"), "w") as a:
                a.write("index,start,end,grains,clog,kind\n")
                a.write("0,0,1,99999,0,first\n")
                for i, s in enumerate(sizes):
                    a.write("%d,%d,%d,%d,%d,full\n" % (i + 1, i, i + 1, s, i + 1))
                a.write("%d,0,1,88888,,cut\n" % (len(sizes) + 1))


def cases(out):
    with open(os.path.join(out, "avalanches_cases.tsv")) as f:
        return {r["case"]: r for r in csv.DictReader(f, delimiter="\t")}


rng = np.random.default_rng(11)
with tempfile.TemporaryDirectory() as tmp:
    q = 0.95
    geo = [rng.geometric(1 - q, 400).tolist() for _ in range(2)]
    uni = rng.integers(20, 41, 800).tolist()
    make(os.path.join(tmp, "s"), [("g", geo[0]), ("g", geo[1]), ("u", uni)])
    subprocess.run([sys.executable, script, os.path.join(tmp, "out"), os.path.join(tmp, "s")], check=True,
                   stdout=subprocess.DEVNULL)
    c = cases(os.path.join(tmp, "out"))
    g, u = c["geometry.opening = g"], c["geometry.opening = u"]
    n = int(g["avalanches"])
    check(n == 800 and g["runs"] == "2", "geometric case: %s runs, %d avalanches (first/cut left out?)" % (g["runs"], n))
    se_law = math.sqrt(q / (1 - q) ** 2 / n)
    check(abs(float(g["mean"]) - 1 / (1 - q)) < 3 * se_law, "mean %s against 20" % g["mean"])
    check(abs(float(g["se_mean"]) - se_law) < 0.1 * se_law, "SE %s against %.3f" % (g["se_mean"], se_law))
    tail_n = sum(1 for s in geo[0] + geo[1] if s >= float(g["tail_from"]))
    se_q = math.sqrt(q * (1 - q) ** 2 / tail_n)
    check(abs(float(g["tail_q"]) - q) < 3 * se_q, "tail q %s against 0.95 (SE %.4f)" % (g["tail_q"], se_q))
    check(float(g["ks_p"]) > 0.01, "geometric sizes rejected: p = %s" % g["ks_p"])
    check(float(u["ks_p"]) < 0.01, "uniform sizes not rejected: p = %s" % u["ks_p"])
    check(abs(float(u["cv"]) - math.sqrt((21 ** 2 - 1) / 12) / 30) < 0.02, "uniform CV %s" % u["cv"])
    print(g["mean"], g["tail_q"], g["ks_p"], u["ks_p"], u["cv"])
done("avalanches fit")
