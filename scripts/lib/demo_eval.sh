#!/usr/bin/env bash
# scripts/lib/demo_eval.sh ROOT BIN (scripts/eval demo): scripts/demo's pipeline with its
# defaults (classroom, 4 robots, 12 tasks, seed 1, the rig's map) into BIN/../demo-eval, then
# its summary as ONE JSON object on the last line (scripts/lib/demo_summary.py --json).
set -euo pipefail
root="$1" bin="$2"
out="$(cd "$bin/.." && pwd)/demo-eval"
"$root/scripts/lib/demo_pipeline.sh" --bin "$bin" --out "$out" >&2
python3 "$root/scripts/lib/demo_summary.py" "$out/rig" "$out" rig --json
