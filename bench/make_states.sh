#!/usr/bin/env bash
# Makes the fixed benchmark states bench/states/A.csv (dense, ~2200 grains in the lower half of the
# 24 d channel) and B.csv (the paper's dilute steady state, ~700 grains, t = 1 s of the default
# scene). Deterministic: same build, same files.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
./build/granflow run bench/state_A.toml --out "$tmp/A" >/dev/null
./build/granflow run examples/paper_24d.toml --out "$tmp/B" --until 1.0 >/dev/null
mkdir -p bench/states
cp "$tmp/A/state.csv" bench/states/A.csv
cp "$tmp/B/state.csv" bench/states/B.csv
wc -l bench/states/A.csv bench/states/B.csv
rm -rf "$tmp"
