#!/usr/bin/python3
"""Avalanche sizes of clogging sweeps (issue 14; docs/GEOMETRY.md, "Clogging").

Usage: /usr/bin/python3 scripts/avalanches.py [d=DIAMETER] OUT_DIR SWEEP_DIR [SWEEP_DIR ...]

Reads each SWEEP_DIR/sweep.csv (the swept keys are its columns before `seed`) and each run's
avalanches.csv (measure/clogs.hpp: index,start,end,grains,clog,kind), keeps the "full" avalanches
(between two clogs; the first one depends on the fill and the gate, the last is cut by the run's
end), and per case (the values of the swept keys, seeds pooled) writes to OUT_DIR:

  avalanches_cases.tsv  case, the first swept key's SI value, runs, avalanches, mean size, its standard error (s / sqrt(n)),
                        standard deviation / mean (1 for an exponential law), the exponential
                        tail's fit (below) and its Kolmogorov-Smirnov distance and p-value
  avalanches_ccdf.tsv   per case a block (a title line, then s, P(S >= s) (the complementary
                        cumulative distribution) and s / <s>), blocks two blank lines apart
                        (gnuplot's index)
  avalanches_growth.tsv with d=DIAMETER (metres; the openings in diameters D = x_si / d) and at
                        least three cases with avalanches: the mean size against the opening
                        fitted by the two laws the 2D silo papers discuss (below), their
                        parameters and chi^2; avalanches_growth.gp the same parameters as
                        gnuplot variables (scripts/figures/avalanches_d2.gp draws the laws)

The growth with the opening D (in grain diameters), each fit weighted by the means' standard
errors, by the two laws the abstracts of the 2D silo papers contrast: (1) exponential growth,
reported for 2D experiments (so G. Perez, arXiv:0705.1744 (2007), abstract; Janda et al., EPL 84,
44002 (2008), abstract: no critical outlet size), here ln(<s> + 1) = a + b D^2, a straight-line
fit with sigma = se / (<s> + 1), a and b with their standard errors from the fit's covariance;
(2) a critical divergence at a finite opening, reported for 3D experiments (Zuriguel et al., PRE 71,
051303 (2005), abstract) and favoured by Perez's 2D simulation (abstract), <s> = A (D_c - D)^(-g),
fitted in ln <s> with sigma = se / <s>: for each D_c on a grid above the largest D (steps of 0.001
up to 20 beyond it) the straight line in ln(D_c - D), and the D_c of the least chi^2. (Weighted least
squares, e.g. Press et al., Numerical Recipes, 3rd ed., sec. 15.2 and 15.4.)

The tail: for sizes s >= s0 (s0 the case's median), a geometric law P(S = s) = (1 - q) q^(s - s0)
(the discrete exponential), q by maximum likelihood, q = m / (1 + m) with m the mean of s - s0
(e.g. Johnson, Kemp & Kotz, Univariate Discrete Distributions, 3rd ed., sec. 5.2). The 2D silo
experiments and simulations report exponential tails of the avalanche-size distribution
(Zuriguel et al., Phys. Rev. E 71, 051303 (2005); Janda et al., EPL 84, 44002 (2008)). The fit is
checked by the Kolmogorov-Smirnov distance between the tail's empirical and fitted distribution
functions (at s - 1/2 steps, continuity-corrected); its p-value from the asymptotic Kolmogorov
distribution Q(l) = 2 sum_k (-1)^(k-1) exp(-2 k^2 l^2), l = (sqrt(n) + 0.12 + 0.11/sqrt(n)) D
(Press et al., Numerical Recipes, 3rd ed., sec. 14.3.3). Since q is fitted to the same sizes the
p-value is conservative (Lilliefors): a small one rejects the exponential tail, a large one only
fails to reject it.
"""
import csv
import math
import os
import re
import sys

import numpy as np


def kolmogorov_q(lam):
    if lam < 0.2:
        return 1.0
    return max(0.0, min(1.0, 2 * sum((-1) ** (k - 1) * math.exp(-2 * k * k * lam * lam) for k in range(1, 101))))


def tail_fit(sizes):
    """(s0, q, ks_distance, p, n_tail) of the geometric tail above the median."""
    s = np.sort(np.asarray(sizes, dtype=float))
    s0 = float(np.median(s))
    t = s[s >= s0]
    n = len(t)
    m = float(np.mean(t - s0))
    q = m / (1 + m)
    # Fitted CDF of the tail at integer x >= s0: F(x) = 1 - q^(x - s0 + 1); empirical at x.
    xs = np.unique(t)
    emp = np.array([np.mean(t <= x) for x in xs])
    emp_before = np.array([np.mean(t < x) for x in xs])
    fit = 1 - q ** (xs - s0 + 1)
    fit_before = 1 - q ** (xs - s0)
    dist = float(max(np.max(np.abs(emp - fit)), np.max(np.abs(emp_before - fit_before))))
    lam = (math.sqrt(n) + 0.12 + 0.11 / math.sqrt(n)) * dist
    return s0, q, dist, kolmogorov_q(lam), n


def line_fit(x, y, sigma):
    """Weighted straight line y = a + b x: (a, b, se_a, se_b, chi2)."""
    x, y, w = np.asarray(x, float), np.asarray(y, float), 1 / np.asarray(sigma, float) ** 2
    S, Sx, Sy, Sxx, Sxy = w.sum(), (w * x).sum(), (w * y).sum(), (w * x * x).sum(), (w * x * y).sum()
    det = S * Sxx - Sx * Sx
    a, b = (Sxx * Sy - Sx * Sxy) / det, (S * Sxy - Sx * Sy) / det
    chi2 = float((w * (y - a - b * x) ** 2).sum())
    return a, b, math.sqrt(Sxx / det), math.sqrt(S / det), chi2


def growth_fits(D, mean, se):
    """The two laws of the module's doc on openings D (diameters), means and their standard errors:
    {"exp_d2": (a, b, se_a, se_b, chi2, dof), "critical": (A, g, Dc, chi2, dof)}."""
    D, mean, se = (np.asarray(v, float) for v in (D, mean, se))
    a, b, sa, sb, chi2 = line_fit(D ** 2, np.log(mean + 1), se / (mean + 1))
    out = {"exp_d2": (a, b, sa, sb, chi2, len(D) - 2)}
    best = None
    for dc in D.max() + np.arange(1, 20001) * 1e-3:
        c, m, _, _, chi2c = line_fit(np.log(dc - D), np.log(mean), se / mean)
        if best is None or chi2c < best[3]:
            best = (math.exp(c), -m, dc, chi2c, len(D) - 3)
    out["critical"] = best
    return out


def short(value):
    """'{ reduced = 2.5 }' as '2.5 d'; other values as written."""
    m = re.fullmatch(r"\{\s*reduced\s*=\s*([^ }]+)\s*\}", value.strip())
    return m.group(1) + " d" if m else value


def read_cases(dirs):
    cases = {}
    for d in dirs:
        with open(os.path.join(d, "sweep.csv"), newline="") as f:
            reader = csv.DictReader(f)
            keys = reader.fieldnames[: reader.fieldnames.index("seed")]
            si = [k for k in keys if k.endswith("_si")]
            keys = [k for k in keys if not k.endswith("_si")]
            for row in reader:
                label = " ".join("%s = %s" % (k, short(row[k])) for k in keys)
                with open(os.path.join(d, row["folder"], "avalanches.csv"), newline="") as a:
                    sizes = [int(r["grains"]) for r in csv.DictReader(a) if r["kind"] == "full"]
                try:  # the first swept key's SI value (none for a table such as obstacles)
                    x = float(row[si[0]]) if si else math.nan
                except ValueError:
                    x = math.nan
                c = cases.setdefault(label, {"runs": 0, "sizes": [], "x": x})
                c["runs"] += 1
                c["sizes"] += sizes
    return cases


def main(argv):
    d = None
    if len(argv) > 1 and argv[1].startswith("d="):
        d = float(argv[1][2:])
        argv = argv[:1] + argv[2:]
    if len(argv) < 3:
        sys.exit(__doc__)
    out, dirs = argv[1], argv[2:]
    os.makedirs(out, exist_ok=True)
    cases = read_cases(dirs)
    with open(os.path.join(out, "avalanches_cases.tsv"), "w") as f, \
            open(os.path.join(out, "avalanches_ccdf.tsv"), "w") as g:
        f.write("case\tx_si\truns\tavalanches\tmean\tse_mean\tcv\ttail_from\ttail_q\ttail_decay\tks_distance\tks_p\n")
        blocks = 0
        for label, c in cases.items():
            s = np.array(c["sizes"], dtype=float)
            n = len(s)
            if n < 2:
                f.write("%s\t%g\t%d\t%d\tnan\tnan\tnan\tnan\tnan\tnan\tnan\tnan\n" % (label, c["x"], c["runs"], n))
                continue
            mean, sd = s.mean(), s.std(ddof=1)
            s0, q, dist, p, _ = tail_fit(s)
            decay = -1 / math.log(q) if 0 < q < 1 else math.nan  # grains per e-fold of P(S >= s)
            f.write("%s\t%g\t%d\t%d\t%.2f\t%.2f\t%.3f\t%g\t%.4f\t%.2f\t%.3f\t%.3f\n" %
                    (label, c["x"], c["runs"], n, mean, sd / math.sqrt(n), sd / mean, s0, q, decay, dist, p))
            if blocks:
                g.write("\n\n")  # between blocks only: a trailing pair would make an empty block
            blocks += 1
            g.write('"%s"\t"P(S>=s)"\n' % label.replace('"', "'"))  # the block's title line
            for x in np.unique(s):
                g.write("%g\t%.6f\t%.6f\n" % (x, np.mean(s >= x), x / mean))
    sys.stdout.write(open(os.path.join(out, "avalanches_cases.tsv")).read())
    rows = [(c["x"] / d, np.mean(c["sizes"]), np.std(c["sizes"], ddof=1) / math.sqrt(len(c["sizes"])))
            for c in cases.values() if d and len(c["sizes"]) > 1 and not math.isnan(c["x"])]
    if len(rows) >= 3:
        f = growth_fits(*zip(*sorted(rows)))
        a, b, sa, sb, chi2, dof = f["exp_d2"]
        A, g, dc, chi2c, dofc = f["critical"]
        with open(os.path.join(out, "avalanches_growth.tsv"), "w") as o:
            o.write("law\tparameters\tchi2\tdof\n")
            o.write("ln(<s>+1) = a + b D^2\ta %.3f +- %.3f, b %.4f +- %.4f\t%.2f\t%d\n" % (a, sa, b, sb, chi2, dof))
            o.write("<s> = A (Dc - D)^-g\tA %.4g, g %.3f, Dc %.3f\t%.2f\t%d\n" % (A, g, dc, chi2c, dofc))
        with open(os.path.join(out, "avalanches_growth.gp"), "w") as o:
            o.write("exp_a = %.6g; exp_b = %.6g; crit_A = %.6g; crit_g = %.6g; crit_Dc = %.6g\n" % (a, b, A, g, dc))
        sys.stdout.write(open(os.path.join(out, "avalanches_growth.tsv")).read())


if __name__ == "__main__":
    main(sys.argv)
