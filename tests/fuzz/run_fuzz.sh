#!/usr/bin/env bash
# Fuzz the scene reader and the --set parser with libFuzzer (issue 6).
#   bash tests/fuzz/run_fuzz.sh [RUNS] [extra libFuzzer flags...]     (default RUNS = 1000000)
#   TOLERATE_KNOWN=ON bash tests/fuzz/run_fuzz.sh ...   goes on past the bugs already reported
#   (fuzz_scene.cpp names them; tests/fuzz/crashes/ holds their inputs, replayed by fuzz_known_bugs)
# Needs clang and its runtimes from Debian: apt-get install -y clang libclang-rt-14-dev libomp-14-dev
# (libomp for the library's OpenMP under clang). Configures build-fuzz/ with clang, instruments the
# whole library with -fsanitize=fuzzer-no-link,address,undefined, builds fuzz_scene and runs it on
# a working copy of the seed corpus (tests/fuzz/corpus, known_bugs and the examples), one job.
# A crash leaves crash-* / leak-* / timeout-* files in build-fuzz/findings/; copy the input under
# tests/fuzz/corpus/ when it is bad input that must be refused.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
runs=${1:-1000000}
shift || true
build=$root/build-fuzz
command -v clang++ >/dev/null || { echo "clang++ missing: apt-get install -y clang libclang-rt-14-dev libomp-14-dev"; exit 2; }
san="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANFLOW_RENDER=OFF -DGRANFLOW_TESTS=ON \
    -DGRANFLOW_FUZZ=ON -DGRANFLOW_FUZZ_TOLERATE_KNOWN="${TOLERATE_KNOWN:-OFF}" -DGRANFLOW_SANITIZE=OFF -DCMAKE_CXX_FLAGS="$san" >/dev/null
cmake --build "$build" -j2 --target fuzz_scene
work=$build/corpus-work findings=$build/findings
mkdir -p "$work" "$findings"
cp "$root"/tests/fuzz/corpus/* "$root"/tests/fuzz/known_bugs/*.toml "$root"/examples/*.toml "$work"/
cd "$findings"
# -jobs=1 runs one worker and writes its log to fuzz-0.log; -print_final_stats gives the totals.
set +e
"$build/fuzz_scene" "$work" -runs="$runs" -jobs=1 -workers=1 -max_len=4096 -timeout=20 -rss_limit_mb=2048 \
    -dict="$root/tests/fuzz/scene.dict" -print_final_stats=1 -artifact_prefix="$findings/" "$@"
rc=$?
set -e
log=$findings/fuzz-0.log
[[ -f $log ]] && tail -n 25 "$log"
ls "$findings" | grep -E '^(crash|leak|timeout|oom)-' && echo "findings above, in $findings" || echo "no crashes"
echo "corpus now $(ls "$work" | wc -l) inputs in $work"
exit $rc
