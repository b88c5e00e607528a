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
4. The growth laws (growth_fits): the weighted straight line against numpy.polyfit with weights
   1/sigma (an independent implementation) to 1e-9; exact means of ln(<s> + 1) = 0.5 + 0.3 D^2 at
   D = 2.5, 3, 3.5, 4 give a, b to 1e-9 and chi^2 ~ 0; exact means of 50 (5 - D)^-2 give D_c to
   the grid's step (1e-3), g within 0.01 and chi^2 below 1e-3, and the exponential law fits them
   worse (chi^2 > 1: the two laws are told apart by four openings with 5% errors).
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

sys.path.insert(0, os.path.dirname(script))
from avalanches import growth_fits, line_fit  # noqa: E402

x = np.array([1.0, 2.0, 4.0, 7.0])
y = np.array([0.3, 1.1, 1.7, 3.9])
sig = np.array([0.1, 0.2, 0.1, 0.3])
a, b, _, _, _ = line_fit(x, y, sig)
b_ref, a_ref = np.polyfit(x, y, 1, w=1 / sig)
check(abs(a - a_ref) < 1e-9 and abs(b - b_ref) < 1e-9, "line fit %g %g against polyfit %g %g" % (a, b, a_ref, b_ref))
D = np.array([2.5, 3.0, 3.5, 4.0])
mean = np.exp(0.5 + 0.3 * D ** 2) - 1
f = growth_fits(D, mean, 0.05 * mean)
a, b, _, _, chi2, dof = f["exp_d2"]
check(abs(a - 0.5) < 1e-9 and abs(b - 0.3) < 1e-9 and chi2 < 1e-12 and dof == 2, "exp D^2 fit %s" % (f["exp_d2"],))
mean = 50 * (5 - D) ** -2.0
f = growth_fits(D, mean, 0.05 * mean)
A, g, dc, chi2, dof = f["critical"]
check(abs(dc - 5) <= 1.0001e-3 and abs(g - 2) < 0.01 and chi2 < 1e-3 and dof == 1, "critical fit %s" % (f["critical"],))
check(f["exp_d2"][4] > 1, "the exponential law fits a critical divergence too well: chi2 %g" % f["exp_d2"][4])
print("growth fits", f)
done("avalanches fit")
