#!/usr/bin/env bash
# `granflow sweep` of a hopper discharge with an obstacle and a gate, as a user runs it:
# - DIR/sweep_definition.toml is TOML that Python's tomllib reads, holding every run's values and
#   resolved scene (the obstacle too), and a changed scene key is named by its own path with
#   numbers as written (not 17 digits);
# - DIR/sweep.csv has each run's discharge rate with its error and the clog statistics, the
#   values of each run's summary.json, read by pandas as numeric columns (a missing value is
#   empty, NaN); every CSV of a run folder reads with pandas;
# - the report names discharge rates and clogs, not dense fractions.
# Four runs of 0.3 s, two at a time (about 1 s each).
set -u
bin=$1
py=/usr/bin/python3  # Debian's, with pandas and tomllib (3.11)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
err() { echo "FAIL $*"; fail=1; }

cat >"$tmp/hopper.toml" <<'EOF'
[geometry]
shape = "hopper"
width = { reduced = 20 }
opening = { reduced = 6 }
angle = 60
vertical = { reduced = 10 }
gate = 0.05
[[obstacles]]
name = "disk"
disk = { x = { reduced = 10 }, y = { reduced = 4 }, diameter = { reduced = 3 } }
[fill]
kind = "lattice"
count = 150
[window]
width = { reduced = 2 }
height = { reduced = 4 }
y_bottom = { reduced = 1 }
[time]
dt = { reduced = 1e-4 }
until = 0.3
[contacts]
enabled = true
interval = 0.1
EOF
cat >"$tmp/s.toml" <<'EOF'
scene = "hopper.toml"
seeds = [1, 2]
[[vary]]
key = "geometry.opening"
values = [{ reduced = 2.5 }, { reduced = 6 }]
EOF
"$bin" sweep "$tmp/s.toml" --out "$tmp/out" --jobs 2 >"$tmp/stdout" 2>"$tmp/err"
rc=$?
[[ $rc -eq 0 ]] || { err "sweep: exit $rc"; cat "$tmp/err"; }
grep -q "dense in" "$tmp/err" && { err "a discharge sweep reports dense fractions"; cat "$tmp/err"; }
grep -Eq "geometry.opening=\{ reduced = 6 \} discharge rate [0-9.e+]+ \+- [0-9.e+]+ 1/s \(mean of 2 runs\); clogged at the end in [0-2] of 2 runs" "$tmp/err" \
    || { err "no discharge line for D = 6 d"; cat "$tmp/err"; }

"$py" - "$tmp/out" <<'PY' || fail=1
import glob, json, math, os, sys, tomllib
import pandas as pd
out = sys.argv[1]
bad = []
# The definition: TOML, with the obstacle and the varied values of every run.
with open(os.path.join(out, "sweep_definition.toml"), "rb") as f:
    d = tomllib.load(f)
runs = d["runs"]
if sorted(runs) != ["000_opening-reduced2.5_seed1", "001_opening-reduced2.5_seed2",
                    "002_opening-reduced6_seed1", "003_opening-reduced6_seed2"]:
    bad.append("definition runs %s" % sorted(runs))
for name, r in runs.items():
    g = r["scene"]["geometry"]
    obst = g["obstacles"]
    if len(obst) != 1 or obst[0]["name"] != "disk" or abs(obst[0]["disk"]["diameter"] - 0.006) > 1e-15:
        bad.append("%s: obstacles %s" % (name, obst))
    want_d = 0.005 if "2.5" in name else 0.012
    if abs(g["opening"] - want_d) > 1e-15 or r["vary"]["geometry.opening"] != \
            ("{ reduced = 2.5 }" if "2.5" in name else "{ reduced = 6 }"):
        bad.append("%s: opening %s, vary %s" % (name, g["opening"], r["vary"]))
    summary = json.load(open(os.path.join(out, name, "summary.json")))
    if r["scene"] != summary["scene"]:
        bad.append("%s: the definition's scene is not the run's resolved scene" % name)
# sweep.csv: numeric columns, the summaries' values, empty where a run has none.
t = pd.read_csv(os.path.join(out, "sweep.csv"), float_precision="round_trip")
for col in ["onset_time", "discharge_rate", "discharge_rate_std_error", "clogs", "clogged_at_end",
            "full_avalanches", "mean_avalanche", "mean_avalanche_std_error", "exited"]:
    if col not in t.columns or not pd.api.types.is_numeric_dtype(t[col]):
        bad.append("sweep.csv column %s missing or not numeric (%s)" % (col, t.dtypes.get(col)))
if not t["onset_time"].isna().all():
    bad.append("onset_time of a discharge is not empty: %s" % list(t["onset_time"]))
for _, row in t.iterrows():
    s = json.load(open(os.path.join(out, row["folder"], "summary.json")))
    q, c = s["discharge"], s["clogs"]
    def same(got, want):
        return (want is None and math.isnan(got)) or (want is not None and got == float(want))
    for col, want in [("discharge_rate", q and q["rate"]), ("discharge_rate_std_error", q and q["std_error"]),
                      ("clogs", c["count"]), ("clogged_at_end", int(c["clogged_at_end"])),
                      ("full_avalanches", c["full_avalanches"]), ("mean_avalanche", c["mean_avalanche"]),
                      ("mean_avalanche_std_error", c["mean_avalanche_std_error"]), ("exited", s["exited"])]:
        if not same(row[col], want):
            bad.append("%s: %s = %r, summary.json %r" % (row["folder"], col, row[col], want))
if not (t["discharge_rate"] > 0).any():
    bad.append("no run has a discharge rate: %s" % list(t["discharge_rate"]))
# Every CSV a run wrote reads with pandas, each column numeric but the id lists and names.
text_ok = {"arch_ids", "kind", "wall"}
for path in sorted(glob.glob(os.path.join(out, "*", "*.csv")) + glob.glob(os.path.join(out, "*", "*", "*.csv"))):
    f = pd.read_csv(path)
    for col in f.columns:
        if col not in text_ok and len(f) and not pd.api.types.is_numeric_dtype(f[col]):
            bad.append("%s: column %s is %s" % (path, col, f[col].dtype))
if not glob.glob(os.path.join(out, "*", "contacts", "*.csv")):
    bad.append("no contacts table was read")
for b in bad:
    print("FAIL", b)
sys.exit(1 if bad else 0)
PY

# A changed scene key is named by its path, with its numbers as written.
sed -i 's/diameter = { reduced = 3 }/diameter = { reduced = 4 }/' "$tmp/hopper.toml"
"$bin" sweep "$tmp/s.toml" --out "$tmp/out" --jobs 2 >"$tmp/stdout" 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 ]] || { err "changed obstacle: exit $rc, want 2"; cat "$tmp/err"; }
grep -qF "run 000_opening-reduced2.5_seed1 has scene.geometry.obstacles[0].disk.diameter = 0.006 there, 0.008 in" "$tmp/err" \
    || { err "changed obstacle: message does not name the key"; cat "$tmp/err"; }
sed -i 's/diameter = { reduced = 4 }/diameter = { reduced = 3 }/; s/^angle = 60/angle = 45/' "$tmp/hopper.toml"
"$bin" sweep "$tmp/s.toml" --out "$tmp/out" --jobs 2 >"$tmp/stdout" 2>"$tmp/err"
grep -qF "has scene.geometry.angle = 60 there, 45 in" "$tmp/err" \
    || { err "changed angle: message does not name geometry.angle"; cat "$tmp/err"; }

[[ $fail -eq 0 ]] && echo "cli sweep of a hopper: all checks passed"
exit $fail
