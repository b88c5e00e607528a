#!/usr/bin/python3
"""Figure 4a redrawn with the window contact number counted with a gap (issue 16;
docs/REPRODUCTION.md, "What the paper's density and contact number may have counted").

Usage: /usr/bin/python3 scripts/fig4a_gap.py DENSE_RUN OUT_DATA_DIR OUT_PNG [LABEL=RUN ...]

DENSE_RUN is a run folder that turned dense (its summary.json has the onset) with
window.contact_gap set; the LABEL=RUN folders (the paper's widths 23.5 d and 24 d, the same gap)
are drawn beside it. The fit T = a m exp(-b N) is scripts/figures.py's (dense_fit: from 0.5 s
before the onset, N > 0, least squares on ln(T/m)); the tables are written in figures.py's block
format and drawn by scripts/figures/fig4a.gp, as Figure 4a is.
"""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from figures import dense_fit, fig4a_samples, gnuplot, write_table  # noqa: E402


def main(argv):
    if len(argv) < 4:
        sys.exit(__doc__)
    dense, out, png = argv[1], argv[2], argv[3]
    s = json.load(open(os.path.join(dense, "summary.json")))
    t_on = s["onset"]["time"]
    if t_on is None:
        sys.exit("fig4a_gap: %s did not turn dense" % dense)
    gap = s["scene"]["window"].get("contact_gap", 0.0) / s["scene"]["grains"]["diameter"]
    os.makedirs(out, exist_ok=True)
    blocks = []
    for spec in argv[4:]:
        label, run = spec.split("=", 1)
        blocks.append((label, ["T_over_m_J_per_kg"], [(n, t) for n, t, _ in fig4a_samples(run)]))
    write_table(os.path.join(out, "fig4a_gap_runs.tsv"), "Fig. 4a with contact gap %g d: N and T/m (J/kg)." % gap,
                blocks)
    fit, br, rest = dense_fit(fig4a_samples(dense), t_on)
    label = "dense run, gap %g d" % gap
    write_table(os.path.join(out, "fig4a_gap_dense.tsv"),
                "Fig. 4a with contact gap %g d: the dense run's samples, not fitted / fitted." % gap,
                [(label + ", not fitted", ["T_over_m_J_per_kg"], rest),
                 (label + ", fitted (t >= %.2f s)" % (t_on - 0.5), ["T_over_m_J_per_kg"], br)])
    write_table(os.path.join(out, "fig4a_gap_fit.tsv"), "Fig. 4a with contact gap %g d: T/m = a exp(-b N)." % gap,
                [("a_J_per_kg", ["b", "samples"], [fit])] if fit else [])
    gnuplot("fig4a.gp", data=os.path.join(out, "fig4a_gap_runs.tsv"), dense=os.path.join(out, "fig4a_gap_dense.tsv"),
            fitdata=os.path.join(out, "fig4a_gap_fit.tsv"), out=png)
    # The paper's line may have been drawn through every point of its figure (the dilute widths'
    # and the dense run's together): the same least squares over all plotted samples, for reference.
    every = [(n, t, 1e9) for _, _, rows in blocks for n, t in rows if n > 0] + [(n, t, 1e9) for n, t in br + rest if n > 0]
    fit_all, _, _ = dense_fit(every, 1e9)
    if fit_all:
        print("gap %g d, every plotted sample with N > 0: a = %.4g J/kg, b = %.4g (%d samples)" % ((gap,) + fit_all))
    if fit:
        print("gap %g d: a = %.4g J/kg, b = %.4g (%d samples); dense-state N mean (fitted samples, t >= onset) %.3f"
              % (gap, fit[0], fit[1], fit[2],
                 sum(n for n, _, t in fig4a_samples(dense) if t >= t_on) / max(1, sum(1 for _, _, t in fig4a_samples(dense) if t >= t_on))))


if __name__ == "__main__":
    main(sys.argv)
