#!/usr/bin/env bash
# scripts/lib/agent_calibration_eval.sh ROOT BIN [demo flags...] (scripts/eval agent-calibration):
# what the served calibration buys the fleet. scripts/demo's pipeline twice on the same rig
# output: the fleet robots have the rig robot's TRUE wheels (5 % off) and sonar mounts
# (fleet-sim --true-like calibration-eval:ref), the agents once applying the calibration the
# server serves them (CALIBRATION_<id>) and once ignoring it (fleet-agent --no-calibration).
# Into BIN/../agent-calibration-eval/{on,off}; ONE JSON object on the last line: per setting
# tasks done, collisions, mean task time, and each robot's localization error while localized
# (RMSE; RMSE of the samples within 1 m of the truth, i.e. tracking, and the share of localized
# samples further off, i.e. at the wrong place: fleet-render --json against the simulator's truth).
set -euo pipefail
root="$1" bin="$2"; shift 2
out="$(cd "$bin/.." && pwd)/agent-calibration-eval"
rm -rf "$out"; mkdir -p "$out"
"$root/scripts/lib/demo_pipeline.sh" --bin "$bin" --out "$out/on" --agent-calibration on "$@" >&2
mkdir -p "$out/off"; cp -r "$out/on/rig" "$out/off/rig"
DEMO_REUSE_RIG=1 "$root/scripts/lib/demo_pipeline.sh" --bin "$bin" --out "$out/off" --agent-calibration off "$@" >&2
python3 - "$out" <<'PY'
import glob, json, os, re, sys
out = sys.argv[1]
result = {}
for setting in ("on", "off"):
    d = os.path.join(out, setting)
    fleet = json.loads(open(os.path.join(d, "fleet.json")).read().strip().splitlines()[-1])
    render = json.loads(open(os.path.join(d, "render.json")).read().strip().splitlines()[-1])
    applied = sum(1 for f in glob.glob(os.path.join(d, "fleet", "agent-*.log"))
                  if re.search(r"calibration \d+ from CALIBRATION_\S+ applied", open(f).read()))
    robots = render.get("robots", {})
    rmse = [r["rmse_localized_m"] for r in robots.values() if r.get("localized_fraction", 0) > 0]
    tracking = [r["rmse_right_place_m"] for r in robots.values() if r.get("wrong_place_fraction", 1) < 1]
    result[setting] = {
        "agents_applied_calibration": applied,
        **{k: fleet.get(k) for k in ("tasks", "tasks_done", "tasks_failed", "collisions", "mean_task_s", "sim_s")},
        "rmse_localized_m_mean": round(sum(rmse) / len(rmse), 4) if rmse else None,
        "rmse_right_place_m_mean": round(sum(tracking) / len(tracking), 4) if tracking else None,
        "wrong_place_fraction_mean": round(sum(r.get("wrong_place_fraction", 0) for r in robots.values()) / max(1, len(robots)), 4),
        "robots": {rid: {k: r.get(k) for k in ("rmse_localized_m", "rmse_right_place_m", "wrong_place_fraction", "localized_fraction", "goals")}
                   for rid, r in sorted(robots.items())},
    }
print(json.dumps(result))
PY
