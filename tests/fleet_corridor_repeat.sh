#!/usr/bin/env bash
# The corridor test (tests/fleet_corridor_test.sh) N times in a row, one at a time: how often
# it passes (a rare jam needs many runs to show). Failed runs keep their logs in OUT/runK
# (fleet_run.sh --out, with STATUS, DIRECTIVE and GROUND_TRUTH channels recorded).
#   tests/fleet_corridor_repeat.sh BIN ROOT [N [OUT]]   (N: 20; OUT: a temporary dir, removed)
# Prints ONE JSON object on its last line: runs, passed, jams (runs with tasks unfinished at
# the bound), deadlocks (wait cycles the server broke, summed), robot_collisions,
# wall_collisions (summed), sim_s_mean, sim_s_max.
set -euo pipefail
bin="$(cd "$1" && pwd)"; root="$(cd "$2" && pwd)"; n="${3:-20}"; out="${4:-}"
keep=1; [ -n "$out" ] || { out="$(mktemp -d)"; keep=0; }
mkdir -p "$out"
export FLEET_RUN_LOG_CHANNELS='SIM_EVENT|TASK_STATUS|STATUS_.*|DIRECTIVE_.*|GROUND_TRUTH_.*'
: >"$out/runs.jsonl"
for k in $(seq "$n"); do
  json="$("$root/tests/fleet_corridor_test.sh" "$bin" "$root" --eval --hosts --out "$out/run$k" 2>"$out/run$k.err" | tail -n1)"
  echo "$json" >>"$out/runs.jsonl"
  python3 -c 'import json, sys; r = json.loads(sys.argv[1]); sys.exit(0 if r["tasks_done"] == 6 and r["robot_collisions"] == 0 and r["deadlocks"] == 0 and r["unfinished"] == 0 else 1)' "$json" 2>/dev/null &&
    rm -rf "$out/run$k" "$out/run$k.err"
  echo "corridor run $k of $n: $json" >&2
done
python3 - "$out/runs.jsonl" <<'PY'
import json, sys
runs = []
for line in open(sys.argv[1]):
    try: runs.append(json.loads(line))
    except ValueError: runs.append(None)  # a run that printed no JSON counts as failed
ok = [r for r in runs if r]
passed = sum(1 for r in ok if r["tasks_done"] == 6 and r["robot_collisions"] == 0 and r["deadlocks"] == 0 and r["unfinished"] == 0)
sims = [float(r["sim_s"]) for r in ok]
print(json.dumps({"runs": len(runs), "passed": passed, "jams": sum(1 for r in ok if r["unfinished"] > 0),
                  "no_json": len(runs) - len(ok), "deadlocks": sum(r["deadlocks"] for r in ok),
                  "robot_collisions": sum(r["robot_collisions"] for r in ok),
                  "wall_collisions": sum(r["wall_collisions"] for r in ok),
                  "sim_s_mean": round(sum(sims) / len(sims), 1) if sims else -1, "sim_s_max": max(sims, default=-1)}))
PY
[ "$keep" = 1 ] || rm -rf "$out"
