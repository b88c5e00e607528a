#!/usr/bin/env bash
# Bad input to `granflow run`: exit code 2, one message naming the key, and no output folder.
set -u
bin=$1 scene=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # check NAME EXPECTED_TEXT ARGS...
    local name=$1 want=$2
    shift 2
    "$bin" "$@" >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    if [[ $rc -ne 2 ]]; then echo "FAIL $name: exit $rc, want 2"; cat "$tmp/err"; fail=1; fi
    if ! grep -qF -- "$want" "$tmp/err"; then echo "FAIL $name: stderr lacks '$want':"; cat "$tmp/err"; fail=1; fi
    if [[ -e $tmp/o ]]; then echo "FAIL $name: output folder was created"; fail=1; rm -rf "$tmp/o"; fi
}
check negative-width "channel.width = -1" run "$scene" --out "$tmp/o" --set channel.width=-1
check unknown-key "unknown key" run "$scene" --out "$tmp/o" --set grains.colour=1
check big-dt "too large for the contact law" run "$scene" --out "$tmp/o" --set 'time.dt={reduced=0.01}'
printf '[channel]\nwidth = 0.048\nlength = 0.3\nopenning = 0.019\n[time]\ndt = 1e-6\nuntil = 1\n' >"$tmp/misspelt.toml"
check misspelt-required "misspelt.toml:4:12: channel.openning = 0.019: unknown key, nearest allowed: 'opening'" \
    run "$tmp/misspelt.toml" --out "$tmp/o"
check number-as-written "channel.width = -0.05: must be > 0" run "$scene" --out "$tmp/o" --set channel.width=-0.05
check missing-file "cannot read" run "$tmp/none.toml" --out "$tmp/o"
printf '[channel]\nwidth = "wide"\n' >"$tmp/bad.toml"
check wrong-type "bad.toml:2" run "$tmp/bad.toml" --out "$tmp/o"
# Placements that do not fit the channel, found at load. A 3 d channel: the default inflow band
# (4 d) would put arrivals in the floor.
quick=(--until 0.02 --set movie.enabled=false --set 'snapshots.times=[]' --set dump.enabled=false)
printf '[channel]\nwidth=0.048\nlength=0.006\nopening=0.019\n[inflow]\nrate=500\n[time]\ndt=1e-6\nuntil=0.02\n' \
    >"$tmp/shortL3.toml"
check short-default-band "shortL3.toml (default: 4 d): inflow.band = 0.008" run "$tmp/shortL3.toml" --out "$tmp/o"
check short-default-band-length "channel.length = 0.006 m (" run "$tmp/shortL3.toml" --out "$tmp/o"
check tiny-default-band "channel.length = 0.001 m" run "$tmp/shortL3.toml" --out "$tmp/o" \
    --set channel.length=0.001 --set inflow.rate=1000
check short-random-fill "fill.height = 0" run "$tmp/shortL3.toml" --out "$tmp/o" --set inflow.rate=0 \
    --set fill.kind=random --set fill.count=5
# fill.kind = "file": grains outside the container the step guard enforces, too large, overlapping.
state() { printf 'id,x,y,vx,vy,w,r,m\n%s' "$1" >"$tmp/state.csv"; }
file_fill=(--set fill.kind=file --set "fill.file=\"$tmp/state.csv\"")
state $'0,0.5,0.1,0,0,0,0.001,1e-06\n'
check file-grain-outside "state.csv:2: grain 0 at x = 0.5 m" run "$scene" --out "$tmp/o" "${file_fill[@]}" "${quick[@]}"
state $'0,0.01,-0.5,0,0,0,0.001,1e-06\n'
check file-grain-below "outside the container" run "$scene" --out "$tmp/o" "${file_fill[@]}" "${quick[@]}"
state $'0,0.01,-0.002,0,0,0,0.001,1e-06\n'
check file-grain-under-floor "outside the channel" run "$scene" --out "$tmp/o" "${file_fill[@]}" "${quick[@]}"
state $'0,0.024,0.1,0,0,0,0.03,1e-06\n'
check file-grain-too-large "grain 0 has r = 0.03 m" run "$scene" --out "$tmp/o" "${file_fill[@]}" "${quick[@]}"
state $'0,0.01,0.1,0,0,0,0.001,1e-06\n1,0.0100001,0.1,0,0,0,0.001,1e-06\n'
check file-grains-overlap "state.csv:3: grains 0 (line 2) and 1 (line 3) overlap" \
    run "$scene" --out "$tmp/o" "${file_fill[@]}" "${quick[@]}"
# Keys without effect, and a window outside the channel (past its top, or sideways).
check count-without-kind "fill.count = 10: has no effect" run "$scene" --out "$tmp/o" --set fill.count=10 "${quick[@]}"
check window-past-top "window.y_bottom = 0.095" run "$scene" --out "$tmp/o" --set channel.length=0.1 \
    --set window.y_bottom=0.095 "${quick[@]}"
printf '[channel]\nwidth=0.048\nlength=0.1\nopening=0.019\n[window]\nx_center=0.001\n[time]\ndt=1e-6\nuntil=0.02\n' \
    >"$tmp/winpartial.toml"
check negative-contact-gap "window.contact_gap = -0.001: must be >= 0" run "$scene" --out "$tmp/o" \
    --set window.contact_gap=-0.001
check window-sideways "winpartial.toml:6:10: window.x_center = 0.001" run "$tmp/winpartial.toml" --out "$tmp/o"
# The control: a short channel with room for the default band (L = 8 d) runs, and its grains leave
# through the opening only.
"$bin" run "$tmp/shortL3.toml" --out "$tmp/ok" --set channel.length=0.016 --set fill.kind=random \
    --set fill.count=20 --until 0.2 >/dev/null 2>"$tmp/err" ||
    { echo "FAIL short channel control: exit $?"; cat "$tmp/err"; fail=1; }
if [[ -s $tmp/ok/exits.csv ]]; then
    awk -F, 'NR > 1 && ($4 <= 0.0145 || $4 >= 0.0335) { bad = 1 } END { exit bad }' "$tmp/ok/exits.csv" ||
        { echo "FAIL short channel control: an exit outside the opening"; fail=1; }
    [[ $(wc -l <"$tmp/ok/exits.csv") -gt 5 ]] || { echo "FAIL short channel control: too few exits"; fail=1; }
else
    echo "FAIL short channel control: no exits.csv"
    fail=1
fi
# An existing non-empty folder is not written into without --force.
mkdir -p "$tmp/full" && echo keep >"$tmp/full/keep.txt"
"$bin" run "$scene" --out "$tmp/full" --until 0.001 >/dev/null 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 ]] || { echo "FAIL non-empty out: exit $rc"; fail=1; }
[[ $(ls "$tmp/full") == keep.txt ]] || { echo "FAIL non-empty out: folder changed"; fail=1; }
# --until and restitution --speed: 0, negative, nan, inf are refused, never read as "not given".
for u in 0 -1 nan inf; do
    check "until-$u" "--until: must be a positive finite number" run "$scene" --out "$tmp/o" --until "$u"
done
check speed-negative "--speed: must be a positive finite number" restitution "$scene" --speed -1
[[ $fail -eq 0 ]] && echo "cli bad input: all checks passed"
exit $fail
