#!/usr/bin/env bash
# granflow on a LIGGGHTS run: Debian's liggghts runs tests/liggghts/silo2d.in (a 2D pile writing
# dump custom), check_liggghts.py compares what granflow reads and counts with an independent
# Python parse and count, and renders the trajectory as a movie. Skipped (77) without liggghts.
set -u
granflow=$(realpath "$1") probe=$(realpath "$2") here=$(realpath "$3")
command -v liggghts >/dev/null || { echo "SKIP: no liggghts (Debian package liggghts)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$tmp" && liggghts -in "$here/silo2d.in" -log none >liggghts.out 2>&1) ||
    { echo "FAIL: liggghts"; tail -n 20 "$tmp/liggghts.out"; exit 1; }
/usr/bin/python3 "$here/check_liggghts.py" "$tmp" "$probe" "$granflow"
