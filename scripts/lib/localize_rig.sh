#!/usr/bin/env bash
# scripts/lib/localize_rig.sh ROOT BIN [WORLD] [RUNS] (scripts/eval localize-rig): global sonar
# localization on the map the RIG builds, not on the ground truth: the rig's chain
# (scripts/lib/rig_pipeline.sh, seed 1) makes WORLD's sonar map, then localize-eval runs
# RUNS seeded runs on it and the same runs on the world's ground truth (sonar view). The
# last line is ONE JSON object: {"<world>": {<on the rig's map>}, "<world>-truth": {...}}.
set -euo pipefail
root="$1" bin="$2" world="${3:-classroom}" runs="${4:-20}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$root/scripts/lib/rig_pipeline.sh" "$bin" "$work/rig" "$world" 1
rig_json="$("$bin/localize-eval" --worlds "$world" --runs "$runs" --map "$work/rig/sonar-map.yaml" | tail -n 1)"
truth_json="$("$bin/localize-eval" --worlds "$world" --runs "$runs" | tail -n 1)"
python3 - "$world" "$rig_json" "$truth_json" <<'PY'
import json, sys
world, rig, truth = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
print(json.dumps({world: rig[world], world + "-truth": truth[world]}))
PY
