#!/usr/bin/python3
"""Avalanche sizes of clogging sweeps (issue 14; docs/GEOMETRY.md, "Clogging").

Usage: /usr/bin/python3 scripts/avalanches.py OUT_DIR SWEEP_DIR [SWEEP_DIR ...]

Reads each SWEEP_DIR/sweep.csv (the swept keys are its columns before `seed`) and each run's
avalanches.csv (measure/clogs.hpp: index,start,end,grains,clog,kind), keeps the "full" avalanches
(between two clogs; the first one depends on the fill and the gate, the last is cut by the run's
end), and per case (the values of the swept keys, seeds pooled) writes to OUT_DIR:

  avalanches_cases.tsv  case, the first swept key's SI value, runs, avalanches, mean size, its standard error (s / sqrt(n)),
                        standard deviation / mean (1 for an exponential law), the exponential
                        tail's fit (below) and its Kolmogorov-Smirnov distance and p-value
  avalanches_ccdf.tsv   per case a block (a title line, then s and P(S >= s), the complementary
                        cumulative distribution), blocks two blank lines apart (gnuplot's index)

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
                g.write("%g\t%.6f\n" % (x, np.mean(s >= x)))
    sys.stdout.write(open(os.path.join(out, "avalanches_cases.tsv")).read())


if __name__ == "__main__":
    main(sys.argv)
