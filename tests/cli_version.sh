#!/usr/bin/env bash
# `granflow --version`: exit 0 and three lines on stdout, the version (VERSION, CMake's project
# version), the build id (the one summary.json records: commit, compiler, build type) and the pair
# kernel in use, which GRANFLOW_PAIR_KERNEL=portable turns to the portable one. With the AVX-512
# kernel on this CPU, a run's logs are the same bytes with either kernel, with the viscous law and
# with the spring and its rolling resistance.
# Usage: cli_version.sh GRANFLOW VERSION SCENE
set -u
bin=$1 version=$2 scene=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
out=$("$bin" --version 2>"$tmp/err")
rc=$?
[[ $rc -eq 0 ]] || { echo "FAIL: --version exit $rc"; cat "$tmp/err"; fail=1; }
mapfile -t lines <<<"$out"
[[ ${#lines[@]} -eq 3 ]] || { echo "FAIL: want 3 lines, got: $out"; fail=1; }
[[ ${lines[0]} == "granflow $version" ]] || { echo "FAIL: line 1 '${lines[0]}', want 'granflow $version'"; fail=1; }
[[ ${lines[1]} =~ ^build:\ [0-9a-z-]+\ [A-Za-z]+-[0-9.]+\ [A-Za-z]+$ ]] || { echo "FAIL: line 2 '${lines[1]}'"; fail=1; }
[[ ${lines[2]} =~ ^pair\ kernel:\ (avx512|portable)\ \(.+\)$ ]] || { echo "FAIL: line 3 '${lines[2]}'"; fail=1; }
forced=$(GRANFLOW_PAIR_KERNEL=portable "$bin" --version | tail -1)
[[ $forced == "pair kernel: portable ("* ]] || { echo "FAIL: with GRANFLOW_PAIR_KERNEL=portable: '$forced'"; fail=1; }
# The build id is the summary's.
"$bin" run "$scene" --out "$tmp/run" --until 0.01 --set movie.enabled=false --set dump.enabled=false \
    --set 'snapshots.times=[]' >/dev/null 2>"$tmp/err" || { echo "FAIL: run"; cat "$tmp/err"; fail=1; }
id=${lines[1]#build: }
grep -q "\"build_id\" *: *\"$id\"" "$tmp/run/summary.json" || { echo "FAIL: summary's build_id is not '$id'"; grep build_id "$tmp/run/summary.json"; fail=1; }
if [[ ${lines[2]} == "pair kernel: avx512"* ]]; then
    GRANFLOW_PAIR_KERNEL=portable "$bin" run "$scene" --out "$tmp/portable" --until 0.01 \
        --set movie.enabled=false --set dump.enabled=false --set 'snapshots.times=[]' >/dev/null 2>&1
    for f in timeseries.csv state.csv exits.csv; do
        cmp -s "$tmp/run/$f" "$tmp/portable/$f" || { echo "FAIL: $f differs between the kernels"; fail=1; }
    done
    # The spring with its rolling resistance (its own kernels, pair_kernel_spring), on 1 and 2
    # threads: the same bytes with either kernel.
    spring=(--set 'contact.tangential="spring"' --set 'contact.rolling="sds"' --set contact.mu_roll=0.1
            --set movie.enabled=false --set dump.enabled=false --set 'snapshots.times=[]' --until 0.01)
    for t in 1 2; do
        "$bin" run "$scene" --out "$tmp/spring$t" --threads $t "${spring[@]}" >/dev/null 2>"$tmp/err" ||
            { echo "FAIL: spring run"; cat "$tmp/err"; fail=1; }
        GRANFLOW_PAIR_KERNEL=portable "$bin" run "$scene" --out "$tmp/spring-p$t" --threads $t \
            "${spring[@]}" >/dev/null 2>&1
        for f in timeseries.csv state.csv exits.csv; do
            cmp -s "$tmp/spring$t/$f" "$tmp/spring-p$t/$f" ||
                { echo "FAIL: $f of the spring on $t threads differs between the kernels"; fail=1; }
        done
    done
fi
exit $fail
