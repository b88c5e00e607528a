#!/usr/bin/python3
"""Checks scripts/discharge_fit.py's Beverloo fit on synthetic discharge rates.

The rates are made here by the law written out directly, Q = C rho sqrt(g) (D - k d)^(3/2), with
known k and C (not through the fit's own linearisation), at the sweep's openings and with the
sweep's units (d = 2 mm, g = 4.9 m/s^2, about 1.05 beads per d^2). Three checks:
  1. exact data: k and C come back to rounding (relative 1e-9: the fit is a closed-form 2x2
     solve, so only floating-point rounding, about 1e-13 here, separates them);
  2. noisy data (Gaussian, 1 % of Q per point, as the seed means of the sweep): over 400
     independent realisations the mean k and C lie within 4 standard errors of the mean of the
     true ones (a 4-sigma band: a false failure about once in 16000 runs, and the seed is fixed),
     and the standard errors the fit reports agree with the spread of the estimates within 15 %
     (the spread of 400 samples is known to 1/sqrt(800) = 3.5 %; the reported SE, scaled by the
     reduced chi^2 with 11 dof, is biased low by c4(12) = 0.978 and its mean over 400 fits varies
     by about 1 %, so 15 % leaves room for those and catches a wrong Jacobian, which is off by
     a factor of order one);
  3. with equal weights the weighted R^2 equals the square of Pearson's correlation of D and
     Q^(2/3), an identity of least squares with an intercept, computed here with numpy.corrcoef;
and the slope helper against a constant-rate exit sequence.
"""

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from checks import check, done  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import discharge_fit as df  # noqa: E402

d, g = 0.002, 4.9
rho = 1.05 / d**2
k_true, C_true = 1.4, 0.75
D = np.arange(6.0, 12.01, 0.5) * d


def law(D):
    return C_true * rho * math.sqrt(g) * (D - k_true * d) ** 1.5





# 1. Exact data.
Q = law(D)
f = df.fit_beverloo(D, Q, 0.01 * Q, rho, 0.0, g, d)
check(abs(f["k"] - k_true) < 1e-9 * k_true, f"exact data: k = {f['k']!r} (true {k_true})")
check(abs(f["C"] - C_true) < 1e-9 * C_true, f"exact data: C = {f['C']!r} (true {C_true})")
check(abs(f["r2"] - 1) < 1e-12, f"exact data: R^2 = {f['r2']!r}")

# 2. Noisy data.
rng = np.random.default_rng(20240614)
ks, Cs, sks, sCs = [], [], [], []
for _ in range(400):
    s = 0.01 * law(D)
    f = df.fit_beverloo(D, law(D) + rng.normal(0.0, s), s, rho, 0.0, g, d)
    ks.append(f["k"]), Cs.append(f["C"]), sks.append(f["se_k"]), sCs.append(f["se_C"])
ks, Cs = np.array(ks), np.array(Cs)
for name, est, se, true in (("k", ks, sks, k_true), ("C", Cs, sCs, C_true)):
    spread = est.std(ddof=1)
    check(abs(est.mean() - true) < 4 * spread / math.sqrt(len(est)),
          f"noisy data: mean {name} = {est.mean():.5f} (true {true}, standard error of the mean {spread / math.sqrt(len(est)):.5f})")
    check(abs(np.mean(se) / spread - 1) < 0.15,
          f"noisy data: mean reported SE of {name} = {np.mean(se):.5f}, spread of the estimates {spread:.5f}")

# 3. R^2 with equal weights against Pearson's r^2.
Qn = law(D) * (1 + rng.normal(0.0, 0.03, len(D)))
y = Qn ** (2 / 3)
a, b, cov, chi2, r2 = df.weighted_line(D, y, np.ones_like(D))
r = np.corrcoef(D, y)[0, 1]
check(abs(r2 - r * r) < 1e-12, f"equal weights: R^2 = {r2:.12f}, Pearson r^2 = {r * r:.12f}")

# The slope helper: exits 1..n at a constant rate of 800 beads/s from t = 0.35 s.
n = np.arange(1, 201)
check(abs(df.slope(0.35 + n / 800.0, n) - 800.0) < 1e-9, "slope of constant-rate exits = 800 beads/s")

done("discharge fit")
