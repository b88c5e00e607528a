#!/usr/bin/env bash
# ThreadSanitizer on the thread team (World::advance): builds test_core with clang and LLVM's
# OpenMP runtime, whose Archer tool tells TSan what OpenMP's own barriers synchronise, and runs the
# multi-threaded tests. Reports from inside libomp itself are suppressed (its internals are not
# instrumented); any report from granflow's code fails the script.
#   bash scripts/tsan.sh            (about 2 minutes on 2 cores; installs clang-14 and libomp-14-dev)
set -euo pipefail
cd "$(dirname "$0")/.."
pkgs=(clang-14 libomp-14-dev)
missing=()
for p in "${pkgs[@]}"; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p"); done
if ((${#missing[@]})); then
    sudo=""; [[ $(id -u) -ne 0 ]] && sudo=sudo
    $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
b=build-tsan
CC=clang-14 CXX=clang++-14 cmake -S . -B "$b" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANFLOW_RENDER=OFF \
    -DCMAKE_CXX_FLAGS="-fsanitize=thread -Wno-pass-failed" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" >/dev/null
cmake --build "$b" -j"$(nproc)" --target test_core >/dev/null
supp=$(mktemp)
trap 'rm -f "$supp"' EXIT
echo "called_from_lib:libomp.so.5" >"$supp"
log=$b/tsan.log
TSAN_OPTIONS="suppressions=$supp halt_on_error=0" OMP_TOOL_LIBRARIES=/usr/lib/llvm-14/lib/libarcher.so \
    "$b/test_core" --gtest_filter='Dynamics.*Thread*:Dynamics.Advance*' >"$log" 2>&1 || true  # TSan exits 66 on a report
grep -E "^\[ +(OK|FAILED) +\]" "$log" || true
if grep -q "WARNING: ThreadSanitizer" "$log"; then
    echo "tsan: data races reported, see $log" >&2
    exit 1
fi
grep -q "FAILED" "$log" && { echo "tsan: tests failed, see $log" >&2; exit 1; }
echo "tsan: no data race reported"
