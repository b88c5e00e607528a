#!/usr/bin/env bash
# What a new user writing a hopper scene from scratch meets, as the program answers it:
# - `granflow check` lists both typos of a scene (exit 2), and of the corrected scene the
#   warnings, the resolved scene (TOML that tomllib reads), the walls (the gate and the disk) and
#   the cost, writing nothing;
# - grains 2 m across (metres for reduced units) are warned about, naming the keys;
# - `granflow run --until` shorter than the gate warns that the gate never opens and runs;
# - a hopper's default window fits it (it was an error for every hopper);
# - a derived bound in a message has 4 significant digits and says so;
# - `granflow render --force-unit` with a colour mode without a force bar is refused.
set -u
bin=$(realpath "$1")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
err() { echo "FAIL $*"; fail=1; }

cat >"$tmp/hopper.toml" <<'EOF'
[geometry]
shape = "hopper"
width = { reduced = 30 }
opening = { reduced = 6 }
angle = 60
vertcal = { reduced = 10 }
gate = 0.3
[[obstacles]]
name = "disk"
disk = { x = { reduced = 15 }, y = { reduced = 4 }, diameter = { reduced = 3 } }
[fill]
kind = "lattice"
height = { reduced = 30 }
gapp = { reduced = 0.01 }
[time]
dt = { reduced = 1e-4 }
until = 0.5
[dump]
enabled = true
interval = 0.005
EOF

# 1. Both typos, before the fill's range error the first one causes.
"$bin" check "$tmp/hopper.toml" >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 ]] || { err "check with typos: exit $rc, want 2"; cat "$tmp/out" "$tmp/err"; }
grep -q "^error: .*hopper.toml:6:.*geometry.vertcal.*nearest allowed: 'vertical'" "$tmp/out" &&
    grep -q "^error: .*hopper.toml:14:.*fill.gapp.*nearest allowed: 'gap'" "$tmp/out" ||
    { err "check with typos: not both named"; cat "$tmp/out"; }
# The other errors after them (check lists every error; run stops at the unknown keys).
[[ $(grep -n "fill.height" "$tmp/out" | head -1 | cut -d: -f1) -gt 2 ]] ||
    { err "check with typos: the range error is not after the unknown keys"; cat "$tmp/out"; }

# 2. The corrected scene: no error; the resolved scene, walls and cost; nothing written.
sed -i 's/^vertcal/vertical/; s/^gapp/gap/' "$tmp/hopper.toml"
mkdir "$tmp/alone" && cp "$tmp/hopper.toml" "$tmp/alone/"
(cd "$tmp/alone" && "$bin" check hopper.toml >"$tmp/out" 2>"$tmp/err")
rc=$?
[[ $rc -eq 0 ]] || { err "check: exit $rc, want 0"; cat "$tmp/out" "$tmp/err"; }
for want in "# Walls" "#   gate: " "#   disk: disk at (0.03, 0.008) m, diameter 0.006 m" "grains at the start: " \
    "steps: 247487 (time.until / time.dt)" "granflow check: hopper.toml: no errors"; do
    grep -qF "$want" "$tmp/out" || { err "check: no '$want'"; cat "$tmp/out"; }
done
[[ $(ls "$tmp/alone") == hopper.toml ]] || { err "check wrote something: $(ls "$tmp/alone")"; }
/usr/bin/python3 - "$tmp/out" <<'PY' || err "check: the resolved scene is not TOML with the scene's values"
import sys, tomllib
text = open(sys.argv[1]).read()
body = text.split("# The resolved scene (SI)\n", 1)[1].split("\n# Walls", 1)[0]
t = tomllib.loads(body)
g = t["geometry"]
assert g["shape"] == "hopper" and g["angle"] == 60 and abs(g["vertical"] - 0.02) < 1e-15, g
assert g["obstacles"][0]["name"] == "disk", g["obstacles"]
# The default window fits the hopper: on the opening, as wide as it.
assert abs(t["window"]["width"] - 0.012) < 1e-15, t["window"]
PY

# 3. Grains of 2 m (a length in metres meant as 2 mm): a warning naming the keys.
"$bin" check "$tmp/hopper.toml" --set grains.diameter=2 --until 1 >"$tmp/out" 2>"$tmp/err"
grep -q "^warning: grains.diameter = 2 m and grains.mass = 1e-06 kg make grains of density 2.387e-07 kg/m^3" "$tmp/out" ||
    { err "2 m grains: no density warning"; cat "$tmp/out"; }
grep -q "^warning: time.until = 1 s is shorter than the fill can settle" "$tmp/out" ||
    { err "2 m grains: no settling warning"; cat "$tmp/out"; }
grep -q "^warning: .*density" <("$bin" check "$tmp/hopper.toml") && err "the 2 mm scene warns about its density"

# 4. --until before the gate: a warning, and the run runs.
"$bin" run "$tmp/hopper.toml" --out "$tmp/short" --until 0.01 >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 0 ]] || { err "--until 0.01: exit $rc, want 0"; cat "$tmp/err"; }
grep -q "warning: geometry.gate = 0.3 s is after time.until = 0.01 s .*the gate never opens in this run" "$tmp/err" ||
    { err "--until 0.01: no warning that the gate never opens"; cat "$tmp/err"; }
# In the file, a gate after time.until stays an error.
"$bin" check "$tmp/hopper.toml" --set geometry.gate=0.6 >"$tmp/out" 2>&1
grep -q "geometry.gate = 0.6: must be at most time.until = 0.5 s" "$tmp/out" || { err "gate after until in the file: not an error"; cat "$tmp/out"; }

# 5. A derived bound: 4 significant digits, and said so.
"$bin" check "$tmp/hopper.toml" --set 'time.dt={reduced=1e-2}' >"$tmp/out" 2>&1
grep -Eq "so dt <= [0-9]\.[0-9]{1,3}e-[0-9]+ s \(derived values to 4 significant digits\)" "$tmp/out" ||
    { err "too large a dt: the bound is not given to 4 digits"; cat "$tmp/out"; }

# 6. --force-unit without the force mode.
dump=$(ls "$tmp"/short/dumps/dump_*.xyz | head -1)
"$bin" render "$dump" --out "$tmp/x.png" --color contact --force-unit N >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 && ! -e $tmp/x.png ]] && grep -q -- "--force-unit and --force-max set the force bar of --color force" "$tmp/err" ||
    { err "--force-unit with --color contact: exit $rc, want 2"; cat "$tmp/err"; }
"$bin" render "$dump" --out "$tmp/x.png" --color force --force-unit N >"$tmp/out" 2>"$tmp/err" ||
    { err "--force-unit N with --color force: refused"; cat "$tmp/err"; }

[[ $fail -eq 0 ]] && echo "cli check: all checks passed"
exit $fail
