#!/usr/bin/python3
"""The discharge studies of docs/GEOMETRY.md: the 2D Beverloo fit over the silo's opening and the
discharge rate against the hopper's angle, from the run folders of two `granflow sweep`s.

    /usr/bin/python3 scripts/discharge_fit.py beverloo SWEEP_DIR FIG_DIR
    /usr/bin/python3 scripts/discharge_fit.py hopper_angle SWEEP_DIR FIG_DIR

SWEEP_DIR is the output folder of `granflow sweep examples/beverloo_sweep.toml` (beverloo) or of
examples/hopper_angle_sweep.toml (hopper_angle). Writes FIG_DIR/beverloo.png, the plotted tables
FIG_DIR/data/beverloo.tsv and beverloo_fit.tsv, and FIG_DIR/beverloo_numbers.md (the numbers
docs/GEOMETRY.md quotes, and the checks per run); or FIG_DIR/hopper_angle.png,
FIG_DIR/hopper_angles.png (one snapshot per angle, side by side), FIG_DIR/data/hopper_angle.tsv
and FIG_DIR/hopper_angle_numbers.md. Prints the numbers file.

Each run's discharge rate Q comes from its summary.json ("discharge": granflow's least-squares
slope of the exit count against the exit time from the ceil(0.2 N)-th to the floor(0.8 N)-th of
the N exits; sweep.csv's discharge_rate too). A point's error is the standard error of the mean
over its seeds; the summary's own least-squares error is printed but not used, since it treats the
successive values of a cumulative count as independent and cannot see one fill differ from
another (it is several times smaller than the seeds' spread). The exits themselves
(exits.csv) give the checks printed per run: the beads left in the container at the window's end,
the longest pause between two exits in the window (a clog would show as a pause) and the ratio of
the slopes over the window's second and first halves (1 for a steady discharge).

The 2D Beverloo law (Beverloo, Leniger & van de Velde, Chem. Eng. Sci. 15, 260 (1961), with the
exponent 3/2 of a slot in two dimensions: Mankoc et al., Granular Matter 9, 407 (2007); Janda,
Zuriguel & Maza, PRL 108, 248001 (2012)) is

    Q = C rho sqrt(g) (D - k d)^(3/2),

Q in beads per second, rho the number of beads per unit area of the settled packing above the
opening (beads / m^2), g gravity, D the opening and d the nominal bead diameter; C and k are
dimensionless. rho is measured, per run, as the mean of the timeseries' window_density (beads per
d^2 in the 9.5 d x 8 d window on the floor over the opening) over the last 0.1 s before the gate
opens, when the fill has settled (examples/beverloo_sweep.toml); rho = window_density / d^2.
C goes with this number density; the area fraction phi = rho pi <d_i^2> / 4 is printed beside it.
"""

import csv
import glob
import json
import math
import os
import subprocess
import sys

import numpy as np

GP_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "figures")


# ---------------------------------------------------------------------------------------------
# The fit (checked by tests/python/discharge_fit_test.py on synthetic data).

def weighted_line(x, y, sigma):
    """Weighted least squares y = a x + b with weights 1/sigma^2.

    Returns (a, b, cov, chi2_red, r2). cov is the covariance of (a, b) from the normal equations,
    (X^T W X)^-1, scaled by the reduced chi^2 of the residuals (as scipy's curve_fit does with
    absolute_sigma=False): the per-point errors here are the standard errors of a mean of a few
    seeds, so their relative sizes are right to weight the points but their common scale is
    itself uncertain by tens of per cent, and the scatter about the line measures it. r2 is the
    weighted coefficient of determination 1 - sum w (y - yhat)^2 / sum w (y - ybar_w)^2
    (ybar_w the weighted mean).
    """
    x, y, sigma = (np.asarray(v, dtype=float) for v in (x, y, sigma))
    w = 1.0 / sigma**2
    X = np.column_stack([x, np.ones_like(x)])
    A = X.T @ (w[:, None] * X)
    a, b = np.linalg.solve(A, X.T @ (w * y))
    res = y - (a * x + b)
    dof = len(x) - 2
    chi2_red = float(np.sum(w * res**2) / dof)
    cov = np.linalg.inv(A) * chi2_red
    ybar = np.sum(w * y) / np.sum(w)
    r2 = 1.0 - np.sum(w * res**2) / np.sum(w * (y - ybar) ** 2)
    return float(a), float(b), cov, chi2_red, float(r2)


def fit_beverloo(D, Q, sigma_Q, rho, sigma_rho, g, d):
    """Fits Q = C rho sqrt(g) (D - k d)^(3/2) to the points (D_i, Q_i +- sigma_Q_i).

    Method: the law is linear after raising both sides to the power 2/3,
        Q^(2/3) = a D + b,  a = (C rho sqrt(g))^(2/3),  b = -a k d,
    so a weighted straight-line fit (weighted_line) gives a and b in closed form, with no
    starting values and no iteration; each point's error is propagated to first order,
    sigma(Q^(2/3)) = (2/3) Q^(-1/3) sigma_Q, which is accurate here since sigma_Q / Q is about a
    per cent (the first-order bias of Q^(2/3) is of the order (sigma_Q/Q)^2, 1e-4, far below the
    errors). Then
        k = -b / (a d),          C = a^(3/2) / (rho sqrt(g)),
    and their standard errors follow from the covariance of (a, b) by the delta method (first
    order), J cov J^T with the gradients
        dk/da = b / (a^2 d),     dk/db = -1 / (a d),
        dC/da = (3/2) a^(1/2) / (rho sqrt(g)),
    and the relative error of rho added to C's in quadrature (rho is measured independently of
    the rates). D, d in m; Q, sigma_Q in beads/s; rho, sigma_rho in beads/m^2; g in m/s^2.
    """
    D, Q, sigma_Q = (np.asarray(v, dtype=float) for v in (D, Q, sigma_Q))
    y = Q ** (2.0 / 3.0)
    sy = (2.0 / 3.0) * Q ** (-1.0 / 3.0) * sigma_Q
    a, b, cov, chi2_red, r2 = weighted_line(D, y, sy)
    k = -b / (a * d)
    jk = np.array([b / (a * a * d), -1.0 / (a * d)])
    se_k = math.sqrt(jk @ cov @ jk)
    C = a**1.5 / (rho * math.sqrt(g))
    se_C_fit = 1.5 * math.sqrt(a) / (rho * math.sqrt(g)) * math.sqrt(cov[0, 0])
    se_C = math.hypot(se_C_fit, C * sigma_rho / rho)
    return {"a": a, "b": b, "cov": cov, "k": k, "se_k": se_k, "C": C, "se_C": se_C,
            "r2": r2, "chi2_red": chi2_red, "n": len(D)}


def slope(t, n):
    """Least-squares slope of the exit numbers n against the times t (beads/s)."""
    t, n = np.asarray(t, dtype=float), np.asarray(n, dtype=float)
    tm = t - t.mean()
    return float(np.sum(tm * (n - n.mean())) / np.sum(tm * tm))


def mean_se(values):
    """Mean and standard error of the mean (sample standard deviation / sqrt(n))."""
    v = np.asarray(values, dtype=float)
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v)))


# ---------------------------------------------------------------------------------------------
# Reading the runs.

def read_run(folder):
    """One complete run's numbers: the summary's discharge and the checks from exits.csv."""
    s = json.load(open(os.path.join(folder, "summary.json")))
    if s.get("interrupted") or s.get("discharge") is None:
        raise SystemExit(f"{folder}: interrupted, or no discharge rate in summary.json")
    sc = s["scene"]
    q = s["discharge"]
    with open(os.path.join(folder, "exits.csv")) as f:
        t = np.sort(np.array([float(r["t_exit"]) for r in csv.DictReader(f)]))
    n_exit = len(t)
    # The window of measure/discharge.cpp: 1-based exit numbers ceil(0.2 N) .. floor(0.8 N).
    first, last = math.ceil(0.2 * n_exit), math.floor(0.8 * n_exit)
    k = np.arange(first, last + 1)
    tw = t[first - 1:last]
    half = len(k) // 2
    total = s["exited"] + s["final_grains"] + s["dropped"]
    gate = sc["geometry"]["gate"]
    with open(os.path.join(folder, "timeseries.csv")) as f:
        before = [r for r in csv.DictReader(f) if float(r["t"]) < gate]
    dens = [float(r["window_density"]) for r in before if float(r["t"]) >= gate - 0.1]
    ke = [float(r["kinetic_energy"]) for r in before]
    d = sc["grains"]["diameter"]
    return {
        "folder": os.path.basename(folder),
        "seed": s["seed"],
        "d": d,
        "poly": sc["grains"]["polydispersity"],
        "g": sc["gravity"]["g"],
        "opening_d": sc["geometry"]["opening"] / d,
        "angle": sc["geometry"].get("angle"),
        "height": sc["channel"]["length"],
        "rate": q["rate"],
        "ols_se": q["std_error"],
        "from": q["from"],
        "to": q["to"],
        "window_exits": q["exits"],
        "exits": n_exit,
        "total": total,
        "left_at_window_end": total - last,
        "max_pause": float(np.max(np.diff(tw))),
        "mean_interval": float((tw[-1] - tw[0]) / (len(tw) - 1)),
        "half_ratio": slope(tw[half:], k[half:]) / slope(tw[:half], k[:half]),
        "rho_d2": float(np.mean(dens)),
        # Settled at the gate: the kinetic energy of the last row before it over its peak.
        "ke_at_gate": ke[-1] / max(ke),
        "wall_seconds": s["wall_seconds"],
    }


def read_sweep(sweep_dir):
    runs = [read_run(os.path.dirname(p)) for p in sorted(glob.glob(os.path.join(sweep_dir, "*", "summary.json")))]
    if not runs:
        raise SystemExit(f"{sweep_dir}: no run folder with a summary.json")
    return runs


def by_value(runs, key, what):
    """The runs grouped by run[key] (sorted), each group of at least two seeds (for its SE)."""
    out = {}
    for r in runs:
        out.setdefault(round(r[key], 6), []).append(r)
    thin = [v for v, rs in out.items() if len(rs) < 2]
    if thin:
        raise SystemExit(f"{what} {thin}: fewer than two complete runs, no standard error")
    return dict(sorted(out.items()))


def gnuplot(script, **files):
    """Runs scripts/figures/<script> with each keyword as a gnuplot string variable."""
    # In a gnuplot single-quoted string a quote is written twice (gnuplot 5.4 manual, "Strings").
    assign = "; ".join(f"{k}='{v.replace(chr(39), chr(39) * 2)}'" for k, v in files.items())
    subprocess.run(["gnuplot", "-e", assign, os.path.join(GP_DIR, script)], check=True)


def check_lines(runs):
    """The per-run checks, one line each."""
    lines = []
    for r in runs:
        lines.append(f"| {r['folder']} | {r['rate']:.1f} | {r['ols_se']:.1f} | {r['from']:.3f}-{r['to']:.3f} | "
                     f"{r['window_exits']} | {r['left_at_window_end']} of {r['total']} | "
                     f"{1e3 * r['max_pause']:.1f} ({1e3 * r['mean_interval']:.2f}) | {r['half_ratio']:.3f} | {r['ke_at_gate']:.1e} |")
    return lines


CHECK_HEAD = ["| run | Q (beads/s) | OLS SE | window (s) | exits in window | beads left at window end | "
              "longest pause, ms (mean interval) | slope 2nd half / 1st half | KE at gate / peak KE |",
              "|---|---|---|---|---|---|---|---|---|"]


def write_numbers(path, md):
    text = "\n".join(md) + "\n"
    with open(path, "w") as f:
        f.write("<!-- written by scripts/discharge_fit.py -->\n" + text)
    print(text)


def beverloo(bev_dir, figs, data):
    md = []
    runs = read_sweep(bev_dir)
    d, g = runs[0]["d"], runs[0]["g"]
    by_D = by_value(runs, "opening_d", "opening (D/d)")
    if len(by_D) < 3:
        raise SystemExit(f"{bev_dir}: {len(by_D)} openings, the fit of two parameters needs at least three")
    Dd, Q, sQ, seeds = [], [], [], []
    for D, rs in by_D.items():
        m, se = mean_se([r["rate"] for r in rs])
        Dd.append(D), Q.append(m), sQ.append(se), seeds.append(len(rs))
    rho_d2, se_rho_d2 = mean_se([r["rho_d2"] for r in runs])
    rho, se_rho = rho_d2 / d**2, se_rho_d2 / d**2
    fit = fit_beverloo(np.array(Dd) * d, Q, sQ, rho, se_rho, g, d)
    with open(os.path.join(data, "beverloo.tsv"), "w") as f:
        f.write("# Silo discharge rate against the opening (scripts/discharge_fit.py): per opening the mean\n"
                "# and standard error over the seeds of summary.json's discharge rate, and Q^(2/3).\n"
                "D_over_d\tQ_beads_per_s\tse_Q\tQ23\tse_Q23\tseeds\n")
        for D, q, s, n in zip(Dd, Q, sQ, seeds):
            f.write(f"{D:g}\t{q:.6g}\t{s:.6g}\t{q ** (2 / 3):.6g}\t{(2 / 3) * q ** (-1 / 3) * s:.6g}\t{n}\n")
    with open(os.path.join(data, "beverloo_fit.tsv"), "w") as f:
        # The fitted line in the plotted units: Q^(2/3) = a d (D/d) + b.
        f.write("# The weighted fit Q^(2/3) = slope (D/d) + intercept, and k, C with their standard errors.\n"
                "slope\tintercept\tk\tse_k\tC\tse_C\tR2\n"
                f"{fit['a'] * d:.8g}\t{fit['b']:.8g}\t{fit['k']:.6g}\t{fit['se_k']:.3g}\t{fit['C']:.6g}\t{fit['se_C']:.3g}\t{fit['r2']:.6f}\n")
    gnuplot("beverloo.gp", data=os.path.join(data, "beverloo.tsv"), fitdata=os.path.join(data, "beverloo_fit.tsv"),
            out=os.path.join(figs, "beverloo.png"))
    # Diameters uniform in [d (1 - p), d (1 + p)] (docs/SCENE.md): <d_i^2> = d^2 (1 + p^2 / 3).
    p = runs[0]["poly"]
    phi = rho * math.pi * d**2 / 4 * (1 + p**2 / 3)
    md += ["## Beverloo fit (silo, 40 d wide)", "",
           f"- runs: {len(runs)} ({len(by_D)} openings x {seeds[0]} seeds), d = {d:g} m, g = {g:g} m/s^2",
           f"- rho = {rho_d2:.4f} +- {se_rho_d2:.4f} beads/d^2 = {rho:.5g} +- {se_rho:.2g} beads/m^2 "
           f"(area fraction {phi:.3f}, with <d_i^2> = d^2 (1 + p^2/3) for p = {p:g})",
           f"- k = {fit['k']:.3f} +- {fit['se_k']:.3f}", f"- C = {fit['C']:.4f} +- {fit['se_C']:.4f}",
           f"- R^2 = {fit['r2']:.5f} (weighted), chi^2/dof = {fit['chi2_red']:.2f} with {fit['n'] - 2} dof", "",
           "| D/d | Q (beads/s) | SE | seeds | fit (beads/s) |", "|---|---|---|---|---|"]
    for D, q, s, n in zip(Dd, Q, sQ, seeds):
        qf = max(fit["a"] * D * d + fit["b"], 0.0) ** 1.5
        md.append(f"| {D:g} | {q:.1f} | {s:.1f} | {n} | {qf:.1f} |")
    md += ["", "Per run:", ""] + CHECK_HEAD + check_lines(runs)
    md += ["", f"Wall time of the runs (summary.json wall_seconds): total {sum(r['wall_seconds'] for r in runs):.0f} s, "
           f"mean {np.mean([r['wall_seconds'] for r in runs]):.1f} s per run", ""]
    write_numbers(os.path.join(figs, "beverloo_numbers.md"), md)


def montage(runs, sweep_dir, out):
    """One snapshot (t = 0.5 s) per run side by side, on one scale, each labelled with its angle.

    Each snapshot is drawn 900 px tall whatever the hopper's height, so each is shrunk by its
    container's height (summary.json's channel.length, the shape's bounding box) over the tallest
    one's: the hoppers then appear on one scale. Pillow (python3-pil, which python3-ase of
    scripts/setup.sh brings in through matplotlib) and the DejaVu font of scripts/setup.sh.
    """
    from PIL import Image, ImageDraw, ImageFont
    tiles = []
    for r in runs:
        png = os.path.join(sweep_dir, r["folder"], "snapshot_t0.5.png")
        if not os.path.exists(png):
            print(f"{png}: missing, {out} not made")
            return
        tiles.append((r, Image.open(png).convert("RGB")))
    h_max = max(r["height"] for r, _ in tiles)
    label_h, gap = 40, 12
    scaled = []
    for r, im in tiles:
        f = r["height"] / h_max
        scaled.append((r, im.resize((round(im.width * f), round(im.height * f)), Image.LANCZOS)))
    H = label_h + max(im.height for _, im in scaled)
    W = sum(im.width for _, im in scaled) + gap * (len(scaled) - 1)
    sheet = Image.new("RGB", (W, H), "white")
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.truetype("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", 24)
    x = 0
    for r, im in scaled:
        sheet.paste(im, (x, H - im.height))  # bottoms (the openings) aligned
        draw.text((x + im.width // 2, 6), f"{r['angle']:g} deg", fill="black", font=font, anchor="ma")
        x += im.width + gap
    sheet.save(out)


def hopper_angle(hop_dir, figs, data):
    md = []
    hruns = read_sweep(hop_dir)
    by_a = by_value(hruns, "angle", "hopper angle")
    with open(os.path.join(data, "hopper_angle.tsv"), "w") as f:
        f.write("# Hopper discharge rate against the inclines' angle to the horizontal (scripts/discharge_fit.py):\n"
                "# per angle the mean and standard error over the seeds of summary.json's discharge rate.\n"
                "angle_deg\tQ_beads_per_s\tse_Q\tseeds\n")
        rows = []
        for a, rs in by_a.items():
            m, se = mean_se([r["rate"] for r in rs])
            rows.append((a, m, se, len(rs)))
            f.write(f"{a:g}\t{m:.6g}\t{se:.6g}\t{len(rs)}\n")
    gnuplot("hopper_angle.gp", data=os.path.join(data, "hopper_angle.tsv"), out=os.path.join(figs, "hopper_angle.png"))
    md += ["## Hopper angle (40 d wide, 7 d opening)", "",
           "| angle to horizontal (deg) | half-angle from vertical (deg) | Q (beads/s) | SE | seeds |",
           "|---|---|---|---|---|"]
    for a, m, se, n in rows:
        md.append(f"| {a:g} | {90 - a:g} | {m:.1f} | {se:.1f} | {n} |")
    md += ["", "Per run:", ""] + CHECK_HEAD + check_lines(hruns)
    md += ["", f"Wall time of the runs (summary.json wall_seconds): total {sum(r['wall_seconds'] for r in hruns):.0f} s, "
           f"mean {np.mean([r['wall_seconds'] for r in hruns]):.1f} s per run", ""]

    montage([min(rs, key=lambda r: r["seed"]) for rs in by_a.values()], hop_dir, os.path.join(figs, "hopper_angles.png"))
    write_numbers(os.path.join(figs, "hopper_angle_numbers.md"), md)


if __name__ == "__main__":
    studies = {"beverloo": beverloo, "hopper_angle": hopper_angle}
    if len(sys.argv) != 4 or sys.argv[1] not in studies:
        sys.exit(__doc__)
    fig_dir = sys.argv[3]
    os.makedirs(os.path.join(fig_dir, "data"), exist_ok=True)
    studies[sys.argv[1]](sys.argv[2], fig_dir, os.path.join(fig_dir, "data"))
