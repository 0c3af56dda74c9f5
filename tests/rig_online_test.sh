#!/usr/bin/env bash
# The calibration rig's online mode as separate processes (docs/rig-online.md): fleet-sim in
# lockstep with the calibration room and its miscalibrated reference robot, and
# `calibration-rig drive --mode calibrate`, which steers the robot on its own laser SLAM pose,
# records the drive and calibrates from the recording; real UDP multicast in one private
# network namespace (scripts/isolated). Checks the issue's floors against the simulator's
# truth: wheel radii and baseline within 0.3 %, every one of the 8 sonars within 1 cm / 0.5 deg.
# With --survey it then drives the survey too (`drive --mode survey` with the calibration just
# made: a covering route through the classroom on the SLAM pose, fleet-sim on the classroom with
# the same robot) and checks its goals and the navigation map's F1 (map-score vs the world's
# ground truth; offline, scripts/eval rig-map: 0.978).
# tests/rig_online_test.sh BIN ROOT [--seed S] [--survey] [--eval]: the last line is ONE JSON
# object (survey_* keys for the survey); with --eval (scripts/eval rig-online) it also has the
# offline path's figures on the same seed (bin/calib-eval: the same manoeuvre simulated in
# process, steered on the TRUE pose) as offline_*, and nothing is checked.
set -euo pipefail
bin="$1"; root="$2"; shift 2
seed=1; eval_mode=0; survey=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seed) seed="$2"; shift 2 ;;
    --eval) eval_mode=1; shift ;;
    --survey) survey=1; shift ;;
    *) echo "rig_online_test.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
bin="$(cd "$bin" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if [ "$survey" = 1 ]; then
  # The classroom with the rig robot (the calibration room's, its true wheels and mounts) at r0's start.
  { sed -n '/^format_version/,/^robots:/p' "$root/maps/classroom.world.yaml" |
      sed "s|^name: classroom|name: classroom-rig|; s|^map: classroom.yaml|map: $root/maps/classroom.yaml|"
    printf '  - id: ref\n    model: reference\n    start: [0.9, 6.4, 0.0]\n'
    sed -n '/^    true:/,$p' "$root/maps/calibration-eval.world.yaml"; } >"$tmp/classroom-rig.world.yaml"
  "$bin/sim-map" --world classroom --out "$tmp/floor-plan.yaml" >/dev/null
fi
start_s=$(date +%s.%N)
"$root/scripts/isolated" bash -c '
  set -euo pipefail
  bin="$1"; tmp="$2"; seed="$3"; survey="$4"; sim=""
  trap '"'"'[ -z "$sim" ] || kill "$sim" 2>/dev/null || true; wait 2>/dev/null || true'"'"' EXIT
  "$bin/fleet-sim" --world calibration-eval --lockstep --seed "$seed" --quiet 2>"$tmp/sim.log" &
  sim=$!
  rc=0
  "$bin/calibration-rig" drive --mode calibrate --out "$tmp/rig" --robot ref --start 1.2,2.5,0 \
    --world calibration-eval --report "$tmp/report.json" --max-sim-s 900 >"$tmp/drive.json" 2>"$tmp/drive.log" || rc=$?
  echo "$rc" >"$tmp/rc"
  kill "$sim" 2>/dev/null || true; wait "$sim" 2>/dev/null || true; sim=""
  if [ "$survey" = 1 ] && [ "$rc" = 0 ]; then
    "$bin/fleet-sim" --world "$tmp/classroom-rig.world.yaml" --lockstep --seed "$seed" --quiet 2>"$tmp/sim-survey.log" &
    sim=$!
    src=0
    "$bin/calibration-rig" drive --mode survey --out "$tmp/survey" --robot ref --start 0.9,6.4,0 \
      --map "$tmp/floor-plan.yaml" --calibration "$tmp/rig/ref.calibration.yaml" --max-sim-s 1500 \
      >"$tmp/survey.json" 2>"$tmp/survey.log" || src=$?
    echo "$src" >"$tmp/survey-rc"
  fi' run "$bin" "$tmp" "$seed" "$survey"
wall_s=$(echo "$(date +%s.%N) - $start_s" | bc)
tr '\r' '\n' <"$tmp/drive.log" | grep -v '^\[' | grep -v '^reading ' >&2 || true
rc="$(cat "$tmp/rc")"
drive="$(tail -n 1 "$tmp/drive.json")"
survey_json="{}"; score="{}"
if [ "$survey" = 1 ]; then
  tr '\r' '\n' <"$tmp/survey.log" | grep -v '^\[' | grep -v '^reading ' | grep -v '^sonar map ' >&2 || true
  if [ -f "$tmp/survey-rc" ]; then
    survey_json="$(tail -n 1 "$tmp/survey.json")"
    [ ! -f "$tmp/survey/sonar-map.yaml" ] ||
      score="$("$bin/map-score" --map "$tmp/survey/sonar-map.yaml" --world classroom \
                 --trajectory "$tmp/survey/survey-trajectory.txt" 2>/dev/null | tail -n 1)"
  else
    survey_json='{"ok": false, "error": "not run: the calibration failed"}'
  fi
fi
offline="{}"
if [ "$eval_mode" = 1 ]; then
  offline="$("$bin/calib-eval" --seed "$seed" 2>/dev/null | tail -n 1)"
fi
python3 - "$drive" "$offline" "$wall_s" "$rc" "$eval_mode" "$seed" "$survey" "$survey_json" "$score" <<'PY'
import json, sys
drive, offline = json.loads(sys.argv[1]), json.loads(sys.argv[2])
wall_s, rc, eval_mode, seed = float(sys.argv[3]), int(sys.argv[4]), sys.argv[5] == "1", int(sys.argv[6])
survey, survey_out, score = sys.argv[7] == "1", json.loads(sys.argv[8]), json.loads(sys.argv[9])
out = {"seed": seed, "rc": rc}
out.update(drive)
out["total_wall_s"] = round(wall_s, 1)
keys = ["wheel_radius_err_pct_max", "baseline_err_pct", "sonar_pos_err_m_max", "sonar_ang_err_deg_max", "solve_cpu_s"]
out.update({"offline_" + k: offline[k] for k in keys if k in offline})
if survey:
    out.update({"survey_" + k: v for k, v in survey_out.items() if k != "mode"})
    out.update({"survey_map_" + k: score[k] for k in ["f1", "precision", "recall", "free_agreement"] if k in score})
fail = []
if not eval_mode:
    if rc != 0 or not drive.get("ok"):
        fail.append("the drive or the calibration failed (rc %d): %s" % (rc, drive.get("error", "see above")))
    floors = {"wheel_radius_err_pct_max": 0.3, "baseline_err_pct": 0.3, "sonar_pos_err_m_max": 0.01,
              "sonar_ang_err_deg_max": 0.5}
    for k, floor in floors.items():
        v = drive.get(k)
        if v is None or not v < floor:
            fail.append("%s = %s, floor %s" % (k, v, floor))
    if drive.get("sonars_calibrated") != 8:
        fail.append("%s of 8 sonars calibrated" % drive.get("sonars_calibrated"))
    if survey:
        # Offline (rig-sim steered on the truth): 30 of 30 goals, F1 0.978 (scripts/eval rig-map);
        # the issue's map floor is F1 >= 0.8 (office).
        if not survey_out.get("ok"):
            fail.append("the survey or its map failed: %s" % survey_out.get("error", "see above"))
        if survey_out.get("goals", 0) < 20 or survey_out.get("goals_reached", 0) < survey_out.get("goals", 0) - 2:
            fail.append("survey goals reached %s of %s" % (survey_out.get("goals_reached"), survey_out.get("goals")))
        if not score.get("f1", 0) >= 0.9:
            fail.append("survey navigation map F1 %s < 0.9" % score.get("f1"))
for f in fail:
    print("FAIL: " + f, file=sys.stderr)
print(json.dumps(out))
sys.exit(1 if fail else 0)
PY
