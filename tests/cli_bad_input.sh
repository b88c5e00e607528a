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
check missing-file "cannot read" run "$tmp/none.toml" --out "$tmp/o"
printf '[channel]\nwidth = "wide"\n' >"$tmp/bad.toml"
check wrong-type "bad.toml:2" run "$tmp/bad.toml" --out "$tmp/o"
# An existing non-empty folder is not written into without --force.
mkdir -p "$tmp/full" && echo keep >"$tmp/full/keep.txt"
"$bin" run "$scene" --out "$tmp/full" --until 0.001 >/dev/null 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 ]] || { echo "FAIL non-empty out: exit $rc"; fail=1; }
[[ $(ls "$tmp/full") == keep.txt ]] || { echo "FAIL non-empty out: folder changed"; fail=1; }
[[ $fail -eq 0 ]] && echo "cli bad input: all checks passed"
exit $fail
