#!/usr/bin/env python3
"""Figures 2-5 of Hu et al. 2004 from granflow's logs, and the numbers of docs/REPRODUCTION.md.

Usage: scripts/figures.py OUT_DIR FIG_DIR
  OUT_DIR holds the sweeps of scripts/reproduce.sh (paper_sweep/, paper_ensemble/,
  paper_sweep_wall_gamma/, paper_sweep_reading_a/) and the onset run (onset/).
  FIG_DIR receives fig2.png ... fig5.png and numbers.md (the report's table, generated).
Plots are drawn by gnuplot (Debian's gnuplot-nox); this script only prepares data and fits.
Standard library only.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

D = 0.002  # m, the reference diameter (the paper's d)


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


def gnuplot(script):
    subprocess.run(["gnuplot"], input=script.encode(), check=True)


def main(out, figs):
    os.makedirs(figs, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="granflow_figures_")
    main_rows = sweep_rows(out, "paper_sweep")
    if not main_rows:
        sys.exit("figures.py: no " + os.path.join(out, "paper_sweep", "sweep.csv"))
    main_rows.sort(key=width_d)

    # Fig. 2: grains in the channel against time, one curve per width (widest on top).
    plots = []
    for r in sorted(main_rows, key=width_d, reverse=True):
        ts = os.path.join(out, "paper_sweep", r["folder"], "timeseries.csv")
        plots.append(f"'{ts}' using 1:2 every ::1 with lines lw 2 title '{width_d(r):g} d'")
    gnuplot(f"""set terminal pngcairo size 900,600 font 'DejaVu Sans,12'
set output '{figs}/fig2.png'
set datafile separator ','
set xlabel 't (s)'; set ylabel 'grains in the channel'
set key left top
set title 'Fig. 2: grains in the channel, W = 20-30 d, D = 9.5 d, 2000 grains/s'
plot {', '.join(plots)}
""")

    # Fig. 3: outflow, window density, window T/m against width (stats over stats_from..until).
    f3 = os.path.join(tmp, "fig3.dat")
    with open(f3, "w") as f:
        for r in main_rows:
            f.write(f"{width_d(r)} {num(r['mean_outflow'])} {num(r['window_density'])} {num(r['window_T_over_m'])}\n")
    gnuplot(f"""set terminal pngcairo size 1200,420 font 'DejaVu Sans,11'
set output '{figs}/fig3.png'
set multiplot layout 1,3 title 'Fig. 3: means over t = {num(main_rows[0]['stats_from']):.2f}-{num(main_rows[0]['stats_to']):.2f} s against channel width'
set xlabel 'W / d'
set ylabel 'outflow (grains/s)'; set yrange [0:2500]
plot '{f3}' using 1:2 with linespoints pt 7 lw 2 notitle, 2000 dt 2 title 'inflow'
set ylabel 'window density (1/d^2)'; set yrange [0:1.2]
plot '{f3}' using 1:3 with linespoints pt 7 lw 2 notitle, 0.8 dt 2 title 'paper dense 0.8'
set ylabel 'window T/m (J/kg)'; set logscale y; set yrange [0.001:1]
plot '{f3}' using 1:4 with linespoints pt 7 lw 2 notitle, 0.05 dt 2 title '0.05', 0.01 dt 3 title 'paper dense 0.01'
unset multiplot
""")

    # Fig. 4a: window contacts against T/m for 23.5 d, 24 d and the dense run; fit T = a m exp(-b N)
    # on the dense run's branch: its samples from 0.5 s before the onset on (the way down from the
    # dilute cluster and the dense state), N > 0, least squares on ln(T/m).
    def series(folder):
        return read_csv(os.path.join(folder, "timeseries.csv"))

    def by_width(w):
        for r in main_rows:
            if abs(width_d(r) - w) < 1e-6:
                return os.path.join(out, "paper_sweep", r["folder"]), r
        return None, None

    # The dense run of Figs. 4 and the table: the narrowest width of the sweep that turned dense,
    # else (the sweep has one seed per width, and near the transition an onset is a chance event)
    # the narrowest dense run of the ensembles.
    dense = [r for r in main_rows if r["onset_time"] != "none"]
    dense_dir, dense_row = (os.path.join(out, "paper_sweep", dense[0]["folder"]), dense[0]) if dense else (None, None)
    dense_from = "paper_sweep"
    if not dense:
        ens = [r for r in sweep_rows(out, "paper_ensemble") if r["onset_time"] != "none"]
        ens.sort(key=lambda r: (width_d(r), int(r["seed"])))
        if ens:
            dense_dir, dense_row = os.path.join(out, "paper_ensemble", ens[0]["folder"]), ens[0]
            dense_from = f"paper_ensemble, seed {ens[0]['seed']}"
    fit = None
    files4 = []
    for label, (folder, row) in [("23.5 d", by_width(23.5)), ("24 d", by_width(24)),
                                 (f"{width_d(dense_row):g} d (dense)" if dense_row else "", (dense_dir, dense_row))]:
        if not folder:
            continue
        pts = [(num(s["window_contacts"]), num(s["window_T_over_m"]), num(s["t"])) for s in series(folder)]
        pts = [p for p in pts if math.isfinite(p[0]) and math.isfinite(p[1]) and p[1] > 0 and p[2] > 0.5]
        path = os.path.join(tmp, "fig4a_" + label.split()[0] + ".dat")
        with open(path, "w") as f:
            for n, t, _ in pts:
                f.write(f"{n} {t}\n")
        files4.append((path, label))
        if row is dense_row and row is not None:
            t_on = num(row["onset_time"])
            br = [(n, t) for n, t, tt in pts if tt >= t_on - 0.5 and n > 0]
            if len(br) > 3:
                xs = [n for n, _ in br]
                ys = [math.log(t) for _, t in br]
                mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
                sxx = sum((x - mx) ** 2 for x in xs)
                sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
                b = -sxy / sxx
                a = math.exp(my + b * mx)
                fit = (a, b, len(br))
    plots = [f"'{p}' using 1:2 with points pt 7 ps 0.5 title '{lab}'" for p, lab in files4]
    if fit:
        plots.append(f"{fit[0]}*exp(-{fit[1]}*x) lw 2 title sprintf('fit T/m = %.3g exp(-%.3g N)', {fit[0]}, {fit[1]})")
    plots.append("0.38*exp(-1.55*x) dt 2 lw 2 title 'paper 0.38 exp(-1.55 N)'")
    gnuplot(f"""set terminal pngcairo size 900,600 font 'DejaVu Sans,12'
set output '{figs}/fig4a.png'
set xlabel 'window contact number N'; set ylabel 'window T/m (J/kg)'
set logscale y; set yrange [0.001:1]; set xrange [0:4]
set title 'Fig. 4a: N against T/m (samples after t = 0.5 s)'
plot {', '.join(plots)}
""")

    # Fig. 4b, 4c: window sin^2 against time.
    for tag, w in (("4b", 23.5), ("4c", 24.0)):
        folder, _ = by_width(w)
        if not folder:
            continue
        extra = ""
        if dense_dir:
            extra = f", '{dense_dir}/timeseries.csv' using 1:11 every ::1 with lines lw 1 title '{width_d(dense_row):g} d (dense)'"
        gnuplot(f"""set terminal pngcairo size 900,400 font 'DejaVu Sans,12'
set output '{figs}/fig{tag}.png'
set datafile separator ','
set xlabel 't (s)'; set ylabel '<sin^2 alpha> in the window'; set yrange [0:1]
set title 'Fig. {tag}: contact orientation, {w:g} d'
plot '{folder}/timeseries.csv' using 1:11 every ::1 with lines lw 1 title '{w:g} d'{extra}, 0.5 dt 2 title 'isotropic'
""")

    # Fig. 5: the onset snapshot of the onset run.
    snap = os.path.join(out, "onset", "onset_snapshot.png")
    if os.path.exists(snap):
        shutil.copy(snap, os.path.join(figs, "fig5.png"))

    # The report's table.
    def mean(xs):
        xs = [x for x in xs if math.isfinite(x)]
        return sum(xs) / len(xs) if xs else float("nan")

    dilute = [r for r in main_rows if r["onset_time"] == "none"]
    widths_dense = [width_d(r) for r in main_rows if r["onset_time"] != "none"]
    widths_dilute = [width_d(r) for r in dilute]
    lines = ["| quantity | paper | granflow | where from |", "| --- | --- | --- | --- |"]
    crit = (f"between {max([w for w in widths_dilute if w < min(widths_dense)] or [float('nan')]):g} d and {min(widths_dense):g} d"
            if widths_dense else f"no width up to {max(widths_dilute):g} d turned dense within the run (see the ensembles)")
    lines.append(f"| critical width (dilute below, dense at and above) | 24 d | {crit} | paper_sweep, one seed per width |")
    lines.append(f"| dilute outflow (grains/s) | 2000 | {mean([num(r['mean_outflow']) for r in dilute]):.0f} (mean over the dilute widths) | paper_sweep |")
    if dense_row:
        lines.append(f"| dense window density (1/d^2) | about 0.8 | {num(dense_row['window_density']):.2f} ({width_d(dense_row):g} d) | {dense_from} |")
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
        crossing = f"{num(crossing):.2f} s" if crossing != "none" else "never"
        lines.append(f"| onset time of the dense run | 2.2 s (24 d) | {num(dense_row['onset_time']):.2f} s ({width_d(dense_row):g} d); N = 1.2 reached at {crossing} | {dense_from} |")
    onset_summary = os.path.join(out, "onset", "summary.json")
    if os.path.exists(onset_summary):
        s = json.load(open(onset_summary))
        t_on = s["onset"]["time"]
        n_on = float("nan")
        if t_on != "none":
            rows_on = read_csv(os.path.join(out, "onset", "timeseries.csv"))
            near = min(rows_on, key=lambda r: abs(num(r["t"]) - t_on))
            n_on = num(near["window_contacts"])
        when = "no onset" if t_on == "none" else f"{t_on:.2f} s, window N = {n_on:.2f}"
        lines.append(f"| Fig. 5 onset snapshot | 24 d at 2.2 s, N = 1.24 | {s['scene']['channel']['width'] / D:g} d, seed {s['seed']}, at {when} | onset run |")
    # Ensembles and variants: fraction of runs that turned dense, per width.
    for name, title in (("paper_ensemble", "five seeds"), ("paper_sweep_wall_gamma", "wall gamma = 100 gamma_n"),
                        ("paper_sweep_reading_a", "normal law reading A")):
        rows = sweep_rows(out, name)
        if not rows:
            continue
        per = {}
        for r in rows:
            per.setdefault(width_d(r), []).append(r["onset_time"] != "none")
        parts = []
        for w in sorted(per):
            k, n = sum(per[w]), len(per[w])
            p = k / n
            parts.append(f"{w:g} d: {k}/{n}" + (f" ({p:.2f} +- {math.sqrt(p * (1 - p) / n):.2f})" if n > 1 else ""))
        lines.append(f"| dense runs, {title} | | {'; '.join(parts)} | {name} |")
    with open(os.path.join(figs, "numbers.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
