#!/usr/bin/env bash
# The calibration rig's online mode as separate processes (docs/rig-online.md): fleet-sim in
# lockstep with the calibration room and its miscalibrated reference robot, and
# `calibration-rig drive --mode calibrate`, which steers the robot on its own laser SLAM pose,
# records the drive and calibrates from the recording; real UDP multicast in one private
# network namespace (scripts/isolated). Checks the issue's floors against the simulator's
# truth: wheel radii and baseline within 0.3 %, every one of the 8 sonars within 1 cm / 0.5 deg.
# tests/rig_online_test.sh BIN ROOT [--seed S] [--eval]: the last line is ONE JSON object;
# with --eval (scripts/eval rig-online) it also has the offline path's figures on the same
# seed (bin/calib-eval: the same manoeuvre simulated in process, steered on the TRUE pose) as
# offline_*, and nothing is checked.
set -euo pipefail
bin="$1"; root="$2"; shift 2
seed=1; eval_mode=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seed) seed="$2"; shift 2 ;;
    --eval) eval_mode=1; shift ;;
    *) echo "rig_online_test.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
bin="$(cd "$bin" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
start_s=$(date +%s.%N)
"$root/scripts/isolated" bash -c '
  set -euo pipefail
  bin="$1"; tmp="$2"; seed="$3"; sim=""
  trap '"'"'[ -z "$sim" ] || kill "$sim" 2>/dev/null || true; wait 2>/dev/null || true'"'"' EXIT
  "$bin/fleet-sim" --world calibration-eval --lockstep --seed "$seed" --quiet 2>"$tmp/sim.log" &
  sim=$!
  rc=0
  "$bin/calibration-rig" drive --mode calibrate --out "$tmp/rig" --robot ref --start 1.2,2.5,0 \
    --world calibration-eval --report "$tmp/report.json" --max-sim-s 900 >"$tmp/drive.json" 2>"$tmp/drive.log" || rc=$?
  echo "$rc" >"$tmp/rc"' run "$bin" "$tmp" "$seed"
wall_s=$(echo "$(date +%s.%N) - $start_s" | bc)
tr '\r' '\n' <"$tmp/drive.log" | grep -v '^\[' | grep -v '^reading ' >&2 || true
rc="$(cat "$tmp/rc")"
drive="$(tail -n 1 "$tmp/drive.json")"
offline="{}"
if [ "$eval_mode" = 1 ]; then
  offline="$("$bin/calib-eval" --seed "$seed" 2>/dev/null | tail -n 1)"
fi
python3 - "$drive" "$offline" "$wall_s" "$rc" "$eval_mode" "$seed" <<'PY'
import json, sys
drive, offline = json.loads(sys.argv[1]), json.loads(sys.argv[2])
wall_s, rc, eval_mode, seed = float(sys.argv[3]), int(sys.argv[4]), sys.argv[5] == "1", int(sys.argv[6])
out = {"seed": seed, "rc": rc}
out.update(drive)
out["total_wall_s"] = round(wall_s, 1)
keys = ["wheel_radius_err_pct_max", "baseline_err_pct", "sonar_pos_err_m_max", "sonar_ang_err_deg_max", "solve_cpu_s"]
out.update({"offline_" + k: offline[k] for k in keys if k in offline})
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
for f in fail:
    print("FAIL: " + f, file=sys.stderr)
print(json.dumps(out))
sys.exit(1 if fail else 0)
PY
