#!/usr/bin/env bash
# multiprocess.demo_pipeline: scripts/demo's whole pipeline, small (2 robots, 3 tasks), on
# the build's binaries (scripts/lib/demo_pipeline.sh). Asserts what the pipeline promises
# at each hand-over: the rig's calibration within the issue's floors (wheels 0.3 %, sonars
# 1 cm / 0.5 deg, against the simulator's truth), its map served by fleet-server as version
# 1 with the calibration, every agent on that served map and applying the calibration served
# for its robot, the run recorded, drawn and summarised. It does not assert that every task gets done: on the rig's map a robot is
# sometimes "localized" at a wrong place (README, *What the demo shows today*: 11/12 in one
# of five runs); multiprocess.fleet_classroom asserts that on the ground truth.
# tests/demo_pipeline_test.sh BIN ROOT
set -euo pipefail
bin="$1"; root="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$root/scripts/lib/demo_pipeline.sh" --bin "$bin" --out "$out" --robots 2 --tasks 3 --seed 2 >"$out/stdout.txt" \
  2>"$out/stderr.txt" || { tail -n 40 "$out/stderr.txt" >&2; fail "the pipeline failed"; }
cat "$out/summary.txt"
for f in summary.txt run.lcmlog run.png rig/ref.calibration.yaml rig/sonar-map.yaml rig/sonar-map.bt; do
  [ -s "$out/$f" ] || fail "no $f"
  grep -q "^wrote: $out/$f$" "$out/stdout.txt" || fail "no 'wrote:' line for $f"
done
python3 - "$out/rig/calibration.json" <<'PY' || fail "calibration outside its floors"
import json, sys
c = json.load(open(sys.argv[1]))
k = c["kinematics"]
worst = max(k[n]["error_pct"] for n in ("wheel_radius_left_m", "wheel_radius_right_m", "baseline_m"))
s = c["sonars"]
assert len(s) == 8 and all("error_m" in x for x in s), "not every sonar calibrated"
pos, ang = max(x["error_m"] for x in s), max(x["error_deg"] for x in s)
print(f"calibration: kinematics {worst:.3f} % off, sonars {pos * 100:.2f} cm / {ang:.2f} deg")
assert worst < 0.3 and pos < 0.01 and ang < 0.5
PY
grep -q "is served as version 1" "$out/fleet/upload.log" || fail "the rig's map was not served: $(cat "$out/fleet/upload.log")"
grep -q "calibration of ref .* is served" "$out/fleet/upload.log" || fail "the calibration was not served"
for a in "$out"/fleet/agent-*.log; do
  grep -q "map version 1 from the fleet server" "$a" || fail "$(basename "$a"): not on the served map"
  # The robots have the rig robot's true parameters (fleet-sim --true-like) and each agent
  # applies the calibration served for it.
  grep -q "calibration [0-9]* from CALIBRATION_r[0-9]* applied" "$a" || fail "$(basename "$a"): served calibration not applied"
done
[ "$(ls "$out"/fleet/agent-*.log | wc -l)" = 2 ] || fail "expected 2 agents"
grep -q '"tasks": 3,' "$out/fleet.json" || fail "fleet.json: $(cat "$out/fleet.json")"
grep -q "^tasks: [0-9]*/3 done" "$out/summary.txt" || fail "the summary has no task line"
echo "PASS"
