#!/usr/bin/env bash
# Configures and builds granflow (Release, warnings as errors) in ./build. Extra arguments go to
# cmake's configure step, e.g. scripts/build.sh -DGRANFLOW_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGRANFLOW_WERROR=ON "$@" >/dev/null
cmake --build build -j"$(nproc)"
