#!/usr/bin/env bash
# Grain-steps per second of the engine on the default 24 d scene (the README's run), read from
# summary.json. Usage: bench/engine_throughput.sh [UNTIL_SECONDS]   (default: the scene's 1.5 s)
set -euo pipefail
cd "$(dirname "$0")/.."
until=${1:-1.5}
out=$(mktemp -d)
./build/granflow run examples/paper_24d.toml --out "$out" --force --until "$until" >/dev/null
python3 - "$out/summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
print(f"steps {d['steps']}  wall {d['wall_seconds']:.2f} s  grain-steps {d['grain_steps']:.4g}  "
      f"grain-steps/s {d['grain_steps_per_second']:.4g}  ns/grain-step {1e9/d['grain_steps_per_second']:.1f}  "
      f"mean grains {d['means']['values']['n_channel']:.0f}")
PY
rm -rf "$out"
