#!/usr/bin/env bash
# Records a short lockstep run (inside its own network namespace) and decodes every
# event with the Java types jar, as lcm-spy and lcm-logplayer-gui would.
set -euo pipefail
bin="$1"; root="$2"; jar="$3"; src="$4"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$root/scripts/isolated" bash -c '
  set -euo pipefail
  bin="$1"; log="$2"; pids=()
  trap '"'"'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true'"'"' EXIT
  lcm-logger --quiet --force "$log" & pids+=($!)
  "$bin/sim-wander" --robot ref --world calibration 2>/dev/null & pids+=($!)
  "$bin/sim-wander" --robot r0 --world calibration 2>/dev/null & pids+=($!)
  "$bin/sim-wander" --robot r1 --world calibration 2>/dev/null & pids+=($!)
  sleep 0.5
  "$bin/fleet-sim" --world calibration --lockstep --duration 3 --quiet
  sleep 0.3' rec "$bin" "$tmp/run.lcmlog"
javac -d "$tmp" -cp /usr/share/java/lcm.jar "$src/DecodeLog.java"
status=0
out="$(java -cp "/usr/share/java/lcm.jar:$jar:$tmp" DecodeLog "$tmp/run.lcmlog" "$jar")" || status=$?
echo "$out"
[ "$status" -eq 0 ] || { echo "FAIL: undecodable events"; exit 1; }
# The laser, sonar, odometry, ground truth, drive, clock and heartbeat channels must all be there.
for c in LASER_ref SONAR_r0 ODOM_r1 GROUND_TRUTH_ref DRIVE_r0 SIM_CLOCK HEARTBEAT; do
  grep -q "^$c decoded [1-9]" <<<"$out" || { echo "FAIL: nothing decoded on $c"; exit 1; }
done
