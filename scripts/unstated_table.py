#!/usr/bin/python3
"""The table of issue 16's unstated choices (docs/REPRODUCTION.md): per sweep folder (one choice,
W swept at D = 9.5 d), the critical width W_c with its standard error (scripts/phase_diagram.py's
logistic fit, or its bracket) and the dense state's window density (grains per d^2), packing (area
fraction) and contact number.

Usage: /usr/bin/python3 scripts/unstated_table.py NAME=SWEEP_DIR [NAME=SWEEP_DIR ...]

The runs end at their onset (onset.stop), one onset.window after it, so the dense state measured
here is its beginning: the mean of each window column over the timeseries rows from the onset time
to the run's end, per dense run, then over the dense runs of the choice (mean and its standard
error over runs). The paper's numbers beside them: W_c 24 d; in the dense state a density of
about 0.8 and a contact number of about 3 (its Fig. 3; MODEL.md).
"""
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from phase_diagram import critical_width, read_runs  # noqa: E402

COLUMNS = ("window_density", "window_packing", "window_contacts")


def dense_state(run_dir, onset):
    sums = {c: [] for c in COLUMNS}
    with open(os.path.join(run_dir, "timeseries.csv"), newline="") as f:
        for row in csv.DictReader(f):
            if float(row["t"]) >= onset:
                for c in COLUMNS:
                    v = float(row.get(c, "nan"))  # no window_packing before it existed
                    if not math.isnan(v):
                        sums[c].append(v)
    return {c: (np.mean(v) if v else math.nan) for c, v in sums.items()}


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    print("choice\truns\tdense\tW_c\tse\thow\t" + "\t".join(c + "\tse" for c in COLUMNS))
    for spec in argv[1:]:
        name, d = spec.split("=", 1)
        runs = read_runs([d], None)
        w = np.array([r[0] for r in runs])
        y = np.array([float(r[3]) for r in runs])
        wc, se, how = critical_width(w, y)
        per_run = []
        with open(os.path.join(d, "sweep.csv"), newline="") as f:
            for row in csv.DictReader(f):
                if row["onset_time"] not in ("", "none"):
                    per_run.append(dense_state(os.path.join(d, row["folder"]), float(row["onset_time"])))
        cells = []
        for c in COLUMNS:
            v = np.array([p[c] for p in per_run if not math.isnan(p[c])])
            if len(v) >= 2:
                cells.append("%.3f\t%.3f" % (v.mean(), v.std(ddof=1) / math.sqrt(len(v))))
            else:
                cells.append("nan\tnan")
        print("%s\t%d\t%d\t%.2f\t%.2f\t%s\t%s" % (name, len(runs), int(y.sum()), wc, se, how, "\t".join(cells)))


if __name__ == "__main__":
    main(sys.argv)
