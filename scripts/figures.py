#!/usr/bin/env python3
"""Data for Figures 2-5 of Hu et al. 2004 from granflow's logs, the figures, and the report's table.

Usage: scripts/figures.py OUT_DIR FIG_DIR
  OUT_DIR holds the sweeps of scripts/reproduce.sh (paper_sweep/, paper_ensemble/,
  paper_sweep_wall_gamma/, paper_sweep_reading_a/) and the onset run (onset/).
  FIG_DIR receives the plotted data tables (FIG_DIR/data/*.tsv), fig2.png ... fig5.png and
  numbers.md (the table of docs/REPRODUCTION.md, which scripts/reproduce.sh splices in).

This script reads the logs (sweep.csv, timeseries.csv, summary.json), picks the runs, fits
Figure 4a's line and writes the tables; the plots are drawn by one gnuplot script per figure,
scripts/figures/fig<N>.gp (Debian's gnuplot-nox), each run as
  gnuplot -e "data='FIG_DIR/data/...tsv'; ...; out='FIG_DIR/fig<N>.png'" scripts/figures/fig<N>.gp
(the exact command is in each script's header), so one figure can be redrawn by hand.

The tables are tab-separated. A table of several runs is a series of gnuplot data blocks (one
per run, two blank lines between them, each block's first line its header: the run's label,
then the column names); a table with no run holds only its comment lines.
Standard library only.
"""
import csv
import json
import math
import os
import struct
import subprocess
import sys

D = 0.002  # m, the reference diameter (the paper's d; examples/paper_24d.toml)
GP_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures")


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def sweep_rows(out, name):
    path = os.path.join(out, name, "sweep.csv")
    return read_csv(path) if os.path.exists(path) else []


def width_d(row):
    return num(row["channel.width_si"]) / D


def series(folder):
    return read_csv(os.path.join(folder, "timeseries.csv"))


def fig4a_samples(folder):
    """Fig. 4a's samples of a run: (N, T/m, t) after t = 0.5 s (past the filling) with both
    defined and T > 0."""
    pts = [(num(s["window_contacts"]), num(s["window_T_over_m"]), num(s["t"])) for s in series(folder)]
    return [q for q in pts if math.isfinite(q[0]) and math.isfinite(q[1]) and q[1] > 0 and q[2] > 0.5]


def dense_fit(pts, t_on):
    """The fit of Fig. 4a on a dense run's samples pts [(N, T/m, t)] with onset t_on: its samples
    from 0.5 s before the onset on (the way down from the dilute cluster, and the dense state)
    with N > 0. T = a m exp(-b N) is linear in N after a logarithm, ln(T/m) = ln a - b N, so a and
    b come from the ordinary least-squares line of y = ln(T/m) on x = N: slope Sxy/Sxx with
    Sxx = sum (x - mean x)^2, Sxy = sum (x - mean x) (y - mean y), intercept mean y - slope mean x
    (e.g. Press et al., Numerical Recipes, 3rd ed., section 15.2); b = -slope, a = exp(intercept).
    Returns ((a, b, samples) or None, the fitted [(N, T)], the others [(N, T)])."""
    br = [(n, t) for n, t, tt in pts if tt >= t_on - 0.5 and n > 0]
    rest = [(n, t) for n, t, tt in pts if not (tt >= t_on - 0.5 and n > 0)]
    if len(br) <= 3:
        return None, br, rest
    xs = [n for n, _ in br]
    ys = [math.log(t) for _, t in br]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    b = -sxy / sxx
    return (math.exp(my + b * mx), b, len(br)), br, rest


def fmt(v):
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return f"{v:.6g}" if math.isfinite(v) else "nan"
    return str(v)


def write_table(path, comment, blocks):
    """Writes blocks [(label, [column names after the first], rows)] as gnuplot data blocks."""
    with open(path, "w") as f:
        for line in comment.strip().splitlines():
            f.write("# " + line + "\n")
        for i, (label, names, rows) in enumerate(blocks):
            if i:
                f.write("\n\n")
            f.write("\t".join([label] + names) + "\n")
            for r in rows:
                f.write("\t".join(fmt(v) for v in r) + "\n")


def gnuplot(script, **files):
    """Runs scripts/figures/<script> with each keyword as a gnuplot string variable."""
    # In a gnuplot single-quoted string a quote is written twice (gnuplot 5.4 manual, "Strings").
    assign = "; ".join(k + "='" + v.replace("'", "''") + "'" for k, v in files.items())
    subprocess.run(["gnuplot", "-e", assign, os.path.join(GP_DIR, script)], check=True)


def png_size(path):
    # Width and height are the first two 4-byte big-endian fields of the IHDR chunk, which
    # follows the 8-byte signature and the chunk's length and type (PNG specification, W3C 2003,
    # sections 5.2, 5.3 and 11.2.2): bytes 16-23 of the file.
    with open(path, "rb") as f:
        head = f.read(24)
    return struct.unpack(">II", head[16:24])


def main(out, figs):
    data = os.path.join(figs, "data")
    os.makedirs(data, exist_ok=True)
    main_rows = sweep_rows(out, "paper_sweep")
    if not main_rows:
        sys.exit("figures.py: no " + os.path.join(out, "paper_sweep", "sweep.csv"))
    main_rows.sort(key=width_d)
    ens_rows = sweep_rows(out, "paper_ensemble")
    ens_dense = sorted((r for r in ens_rows if r["onset_time"] not in ("", "none")), key=lambda r: (width_d(r), int(r["seed"])))

    def run_dir(sweep, row):
        return os.path.join(out, sweep, row["folder"])

    def p(name):
        return os.path.join(data, name)

    # Fig. 2: grains in the channel against time, one block per run of the one-seed sweep (widest
    # first, as the paper lists them), and one per ensemble run that turned dense (onset_time in
    # its sweep.csv), so the transition shows even when no one-seed run is dense.
    def fig2_block(sweep, r, label):
        ts = series(run_dir(sweep, r))
        t_on = num(r["onset_time"])  # nan when the run stayed dilute (empty; "none" before)
        near = min(range(len(ts)), key=lambda i: abs(num(ts[i]["t"]) - t_on)) if math.isfinite(t_on) else -1
        rows = [(num(s["t"]), int(s["n_channel"]), int(s["n_channel"]) if i == near else float("nan"))
                for i, s in enumerate(ts)]
        return (label, ["n_channel", "n_channel_at_onset"], rows)

    columns = ("Columns: t (s), n_channel, n_channel_at_onset (only on the sample nearest the detected\n"
               "onset, onset_time in sweep.csv; nan elsewhere). Source: each run's timeseries.csv.")
    blocks = [fig2_block("paper_sweep", r, f"{width_d(r):g} d") for r in sorted(main_rows, key=width_d, reverse=True)]
    write_table(p("fig2_sweep.tsv"), "Fig. 2: grains in the channel against time, paper_sweep (one seed per width).\n" + columns, blocks)
    blocks = [fig2_block("paper_ensemble", r, f"{width_d(r):g} d seed {r['seed']} (ensemble, dense)") for r in ens_dense]
    write_table(p("fig2_ensemble.tsv"), "Fig. 2: grains in the channel against time, the paper_ensemble runs that turned dense\n"
                "(onset_time != none in sweep.csv); no block when none did.\n" + columns, blocks)
    gnuplot("fig2.gp", data=p("fig2_sweep.tsv"), ensemble=p("fig2_ensemble.tsv"), out=os.path.join(figs, "fig2.png"))

    # Fig. 3: outflow, window packing (area) fraction, window T/m against width: the means over stats_from..until
    # that granflow sweep writes into sweep.csv (README.md, "sweep"), for the one-seed sweep and
    # for every run of the five-seed ensembles, whose widths straddle our transition. Column dense:
    # 1 for a run with a detected onset (onset_time in sweep.csv), else 0. The ensemble's runs are
    # drawn at W + (seed - middle seed) x SEED_SHIFT_D, so that the seeds of one width sit side by
    # side (W_plot); W_d is the width itself.
    SEED_SHIFT_D = 0.12
    # The window's packing fraction (sweep.csv window_packing: the grains' disk areas over the
    # window's area) is drawn against the paper's dense "density of about 0.8" (issue 16: the
    # paper's number reads as an area fraction, since our dense 1.02 grains per d^2 times pi/4
    # is 0.80); the density in grains per d^2 stays in the tables beside it.
    means = ["outflow_per_s", "window_density_per_d2", "window_packing", "window_T_over_m_J_per_kg", "stats_from_s",
             "stats_to_s"]

    def fig3_means(r):
        return (num(r["mean_outflow"]), num(r["window_density"]), num(r["window_packing"]), num(r["window_T_over_m"]),
                num(r["stats_from"]), num(r["stats_to"]))

    def is_dense(r):
        return 1 if r["onset_time"] not in ("", "none") else 0

    rows = [(width_d(r),) + fig3_means(r) + (is_dense(r),) for r in main_rows]
    write_table(p("fig3.tsv"), "Fig. 3: means over [stats_from, stats_to] per width, paper_sweep (sweep.csv); dense: 1 when\n"
                "the run's onset was detected (onset_time != none), else 0.",
                [("W_d", means + ["dense"], rows)])
    seeds = sorted({int(r["seed"]) for r in ens_rows})
    mid = (seeds[0] + seeds[-1]) / 2 if seeds else 0
    rows = [(width_d(r), width_d(r) + (int(r["seed"]) - mid) * SEED_SHIFT_D, int(r["seed"])) + fig3_means(r)
            + (is_dense(r), num(r["onset_time"]))
            for r in sorted(ens_rows, key=lambda r: (width_d(r), int(r["seed"])))]
    write_table(p("fig3_ensemble.tsv"), "Fig. 3: means over [stats_from, stats_to] of every paper_ensemble run (sweep.csv), one row per\n"
                f"run; W_plot = W_d + (seed - {mid:g}) x {SEED_SHIFT_D:g}, where the run is drawn; dense: 1 when its onset was\n"
                "detected, else 0; onset_time_s: nan when none. Only the header when there is no ensemble.",
                [("W_d", ["W_plot", "seed"] + means + ["dense", "onset_time_s"], rows)])
    gnuplot("fig3.gp", data=p("fig3.tsv"), ensemble=p("fig3_ensemble.tsv"), out=os.path.join(figs, "fig3.png"))

    def by_width(w):
        for r in main_rows:
            if abs(width_d(r) - w) < 1e-6:
                return run_dir("paper_sweep", r), r
        return None, None

    # The dense run of Figs. 4 and the table: the narrowest width of the sweep that turned dense,
    # else (the sweep has one seed per width, and near the transition an onset is a chance event)
    # the narrowest dense run of the ensembles (lowest seed first).
    dense = [r for r in main_rows if r["onset_time"] not in ("", "none")]
    dense_dir, dense_row, dense_label = None, None, ""
    dense_from = "paper_sweep"
    if dense:
        dense_dir, dense_row = run_dir("paper_sweep", dense[0]), dense[0]
        dense_label = f"{width_d(dense_row):g} d (dense)"
    elif ens_dense:
        dense_dir, dense_row = run_dir("paper_ensemble", ens_dense[0]), ens_dense[0]
        dense_from = f"paper_ensemble, seed {dense_row['seed']}"
        dense_label = f"{width_d(dense_row):g} d seed {dense_row['seed']} (ensemble, dense)"

    # Fig. 4a: window contact number N against window T/m, samples after t = 0.5 s (past the
    # filling) with both defined and T > 0, for the paper's two widths (23.5 d, 24 d) and the
    # dense run. The paper fits the dense branch with T = 0.38 m exp(-1.55 N)
    # (Hu et al., Acta Phys. Sin. 2004, section 3.2; docs/MODEL.md, "What the paper measures").
    blocks = []
    for w in (23.5, 24.0):
        folder, row = by_width(w)
        if folder and folder != dense_dir:
            blocks.append((f"{w:g} d", ["T_over_m_J_per_kg"], [(n, t) for n, t, _ in fig4a_samples(folder)]))
    write_table(p("fig4a_runs.tsv"), "Fig. 4a: window contact number N and window T/m (J/kg), samples after t = 0.5 s,\n"
                "the paper_sweep runs at the paper's widths 23.5 d and 24 d. Columns: N, T/m.", blocks)
    fit = None
    blocks = []
    if dense_row:
        t_on = num(dense_row["onset_time"])
        fit, br, rest = dense_fit(fig4a_samples(dense_dir), t_on)
        blocks = [(f"{dense_label}, not fitted", ["T_over_m_J_per_kg"], rest),
                  (f"{dense_label}, fitted (t >= {t_on - 0.5:.2f} s)", ["T_over_m_J_per_kg"], br)]
    write_table(p("fig4a_dense.tsv"), "Fig. 4a: N and T/m (J/kg) of the dense run, samples after t = 0.5 s: first block the\n"
                "samples left out of the fit, second the fitted ones (from 0.5 s before the onset, N > 0).\n"
                "No block when no run turned dense.", blocks)
    write_table(p("fig4a_fit.tsv"), "Fig. 4a: least-squares fit of ln(T/m) on N over the dense run's fitted samples,\n"
                "T/m = a exp(-b N) (a in J/kg). No block when there is no fit.",
                [("a_J_per_kg", ["b", "samples"], [(fit[0], fit[1], fit[2])])] if fit else [])
    gnuplot("fig4a.gp", data=p("fig4a_runs.tsv"), dense=p("fig4a_dense.tsv"), fitdata=p("fig4a_fit.tsv"),
            out=os.path.join(figs, "fig4a.png"))

    # Fig. 4b, 4c: window sin^2 against time, the paper's width (23.5 d dilute, 24 d dense in the
    # paper) and the dense run beside it.
    for tag, w in (("4b", 23.5), ("4c", 24.0)):
        folder, _ = by_width(w)
        if not folder:
            continue
        blocks = [(f"{w:g} d", ["window_sin2"], [(num(s["t"]), num(s["window_sin2"])) for s in series(folder)])]
        if dense_dir and dense_dir != folder:
            blocks.append((dense_label, ["window_sin2"], [(num(s["t"]), num(s["window_sin2"])) for s in series(dense_dir)]))
        write_table(p(f"fig{tag}.tsv"), f"Fig. {tag}: window <sin^2 alpha> against t (s): the paper_sweep run at {w:g} d, then the dense run.\n"
                    "Columns: t (s), window_sin2 (nan: no contact in the window).", blocks)
        gnuplot(f"fig{tag}.gp", data=p(f"fig{tag}.tsv"), out=os.path.join(figs, f"fig{tag}.png"))

    # Fig. 5: the onset snapshot that the onset run drew itself, framed with a caption.
    snap = os.path.join(out, "onset", "onset_snapshot.png")
    onset_summary = os.path.join(out, "onset", "summary.json")
    if os.path.exists(snap) and os.path.exists(onset_summary):
        s = json.load(open(onset_summary))
        wpx, hpx = png_size(snap)
        write_table(p("fig5.tsv"), "Fig. 5: the onset run's onset_snapshot.png: its size in pixels, and the run's channel width,\n"
                    "seed and detected onset time (its summary.json).",
                    [("image_width_px", ["image_height_px", "channel_width_d", "seed", "onset_time_s"],
                      [(wpx, hpx, s["scene"]["channel"]["width"] / D, s["seed"], num(s["onset"]["time"]))])])
        gnuplot("fig5.gp", data=p("fig5.tsv"), img=snap, out=os.path.join(figs, "fig5.png"))

    # The report's table.
    def mean(xs):
        xs = [x for x in xs if math.isfinite(x)]
        return sum(xs) / len(xs) if xs else float("nan")

    dilute = [r for r in main_rows if r["onset_time"] in ("", "none")]
    widths_dense = [width_d(r) for r in main_rows if r["onset_time"] not in ("", "none")]
    widths_dilute = [width_d(r) for r in dilute]
    lines = ["| quantity | paper | granflow | where from |", "| --- | --- | --- | --- |"]
    crit = (f"between {max([w for w in widths_dilute if w < min(widths_dense)] or [float('nan')]):g} d and {min(widths_dense):g} d"
            if widths_dense else f"no width up to {max(widths_dilute):g} d turned dense within the run (see the ensembles)")
    lines.append(f"| critical width (dilute below, dense at and above) | 24 d | {crit} | paper_sweep, one seed per width |")
    lines.append(f"| dilute outflow (grains/s) | 2000 | {mean([num(r['mean_outflow']) for r in dilute]):.0f} (mean over the dilute widths) | paper_sweep |")
    if dense_row:
        lines.append(f"| dense window density (1/d^2) | about 0.8 | {num(dense_row['window_density']):.2f} ({width_d(dense_row):g} d) | {dense_from} |")
        lines.append(f"| dense window packing (area) fraction | about 0.8, if the paper's density is one | {num(dense_row['window_packing']):.3f} ({width_d(dense_row):g} d) | {dense_from} |")
        lines.append(f"| dense window T/m (J/kg) | about 0.01 | {num(dense_row['window_T_over_m']):.3g} ({width_d(dense_row):g} d) | {dense_from} |")
        lines.append(f"| dense window contact number | settles near 3 | {num(dense_row['window_contacts']):.2f} ({width_d(dense_row):g} d) | {dense_from} |")
        lines.append(f"| dense window sin^2 | below 0.5 | {num(dense_row['window_sin2']):.3f} ({width_d(dense_row):g} d) | {dense_from} |")
    lines.append(f"| dilute window T/m (J/kg) | 0.05-0.15 | {min(num(r['window_T_over_m']) for r in dilute):.3g}-{max(num(r['window_T_over_m']) for r in dilute):.3g} | paper_sweep |")
    lines.append(f"| dilute window contact number | 0.5-1.2 | {min(num(r['window_contacts']) for r in dilute):.2f}-{max(num(r['window_contacts']) for r in dilute):.2f} | paper_sweep |")
    lines.append(f"| dilute window sin^2 | mostly above 0.5 | {mean([num(r['window_sin2']) for r in dilute]):.3f} (mean over widths) | paper_sweep |")
    if fit:
        lines.append(f"| fit T = a m exp(-b N), dense branch | a = 0.38, b = 1.55 | a = {fit[0]:.3g}, b = {fit[1]:.3g} ({fit[2]} samples) | Fig. 4a |")
    if dense_row:
        crossing = dense_row["contacts_crossing_time"]
        crossing = f"{num(crossing):.2f} s" if crossing not in ("", "none") else "never"
        lines.append(f"| onset time of the dense run | 2.2 s (24 d) | {num(dense_row['onset_time']):.2f} s ({width_d(dense_row):g} d); N = 1.2 reached at {crossing} | {dense_from} |")
    if os.path.exists(onset_summary):
        s = json.load(open(onset_summary))
        t_on = s["onset"]["time"]
        n_on = float("nan")
        if t_on is not None:  # summary.json: null when no onset
            # The window contact number of the timeseries sample nearest the onset time.
            rows_on = read_csv(os.path.join(out, "onset", "timeseries.csv"))
            near = min(rows_on, key=lambda r: abs(num(r["t"]) - t_on))
            n_on = num(near["window_contacts"])
        when = "no onset" if t_on is None else f"{t_on:.2f} s, window N = {n_on:.2f}"
        lines.append(f"| Fig. 5 onset snapshot | 24 d at 2.2 s, N = 1.24 | {s['scene']['channel']['width'] / D:g} d, seed {s['seed']}, at {when} | onset run |")
    # Ensembles and variants: fraction p = k/n of the runs per width that turned dense, with the
    # standard error of a binomial proportion, sqrt(p (1 - p) / n): the binomial distribution's
    # variance of k is n p (1 - p), so that of k / n is p (1 - p) / n.
    for name, title in (("paper_ensemble", "five seeds"), ("paper_sweep_wall_gamma", "wall gamma = 100 gamma_n"),
                        ("paper_sweep_reading_a", "normal law reading A")):
        rows = sweep_rows(out, name)
        if not rows:
            continue
        per = {}
        for r in rows:
            per.setdefault(width_d(r), []).append(r["onset_time"] not in ("", "none"))
        parts = []
        for w in sorted(per):
            k, n = sum(per[w]), len(per[w])
            p_ = k / n
            parts.append(f"{w:g} d: {k}/{n}" + (f" ({p_:.2f} +- {math.sqrt(p_ * (1 - p_) / n):.2f})" if n > 1 else ""))
        lines.append(f"| dense runs, {title} | | {'; '.join(parts)} | {name} |")
    with open(os.path.join(figs, "numbers.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
