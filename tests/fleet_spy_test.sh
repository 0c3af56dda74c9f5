#!/usr/bin/env bash
# scripts/fleet-spy under Xvfb, inside a private network namespace: a short recorded run
# (2 agents) is replayed into lcm-spy with the fleet view open, the screen is captured, then
# lcm-samples sends a message on every channel of the table. Fails if any channel lcm-spy
# lists does not decode, if a table channel is missing, or if the fleet view shows no robots.
# Usage: fleet_spy_test.sh BIN_DIR SOURCE_DIR SCREENSHOT_OUT
set -euo pipefail
bin="$1"; root="$2"; shot="$3"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$(dirname "$shot")"

"$root/scripts/isolated" bash -c '
  set -euo pipefail
  root="$1"; bin="$2"; tmp="$3"; pids=()
  trap '"'"'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true'"'"' EXIT
  mkdir -p "$tmp/run"
  "$root/scripts/lib/run_fleet.sh" --bin "$bin" --world classroom --robots 2 --duration 10 --seed 2 \
    --speed 2 --out "$tmp/run" >"$tmp/run/run.txt" 2>&1
  # -displayfd: Xvfb picks a free display number, so parallel runs cannot collide.
  Xvfb -displayfd 3 -screen 0 1280x800x24 -nolisten tcp 3>"$tmp/display" 2>"$tmp/xvfb.log" &
  pids+=($!)
  for i in $(seq 100); do [ -s "$tmp/display" ] && break; sleep 0.1; done
  export DISPLAY=":$(cat "$tmp/display")"
  "$root/scripts/fleet-spy" --fleet-view --map "$tmp/run/sonar-map.yaml" --report "$tmp/table.tsv" \
    >"$tmp/spy.log" 2>&1 &
  pids+=($!)
  for i in $(seq 300); do [ -s "$tmp/table.tsv" ] && break; sleep 0.1; done
  [ -s "$tmp/table.tsv" ] || { echo "lcm-spy did not start"; cat "$tmp/spy.log"; exit 1; }
  "$root/scripts/fleet-replay" "$tmp/run/run.lcmlog" --speed 1 2>/dev/null
  sleep 1.5
  import -window root "$tmp/screen.png"
  "$bin/lcm-samples" --robot probe --count 3 --period-s 0.3
  sleep 2.5  # two reports of the table
  cp "$tmp/table.tsv" "$tmp/final.tsv"' test "$root" "$bin" "$tmp" || { cat "$tmp/spy.log" 2>/dev/null; fail "run failed"; }

cp "$tmp/screen.png" "$shot"
echo "screenshot: $shot"
table="$tmp/final.tsv"
head -1 "$table" | grep -q "Undecodable" || fail "no lcm-spy channel table: $(head -2 "$table")"
col() { awk -F'\t' -v name="$1" 'NR==1 {for (i = 1; i <= NF; i++) if ($i == name) c = i; next} {print $1 "\t" $c}' "$table"; }
echo "lcm-spy saw $(($(wc -l <"$table") - 1)) channels"
bad_type="$(col Type | awk -F'\t' '$1 != "LCM_SELF_TEST" && ($2 == "" || $2 ~ /^\?\?/)')"
[ -z "$bad_type" ] || fail "channels lcm-spy cannot decode: $bad_type"
bad_count="$(col Undecodable | awk -F"\t" '$1 != "LCM_SELF_TEST" && $2 != "0" && $2 != ""')"
[ -z "$bad_count" ] || fail "undecodable counts: $bad_count"
for c in SIM_CLOCK SIM_EVENT HEARTBEAT MAP_MANIFEST MAP_CHUNK MAP_REQUEST MAP_UPLOAD_MANIFEST MAP_UPLOAD_CHUNK \
         MAP_UPLOAD_REQUEST TASK_SUBMIT TASK_COMMAND TASK_STATUS UPLOAD_CALIBRATION \
         ODOM_probe SONAR_probe LASER_probe GROUND_TRUTH_probe DRIVE_probe STATUS_probe PATH_probe \
         PARTICLES_probe DIRECTIVE_probe CALIBRATION_probe ROBOT_INFO_probe INITIAL_POSE_probe \
         STATUS_r0 STATUS_r1 PARTICLES_r0 GROUND_TRUTH_r1 SONAR_r1 ODOM_r0; do
  grep -q "^$c	" "$table" || fail "lcm-spy never listed $c"
done
col Type | grep -q "^STATUS_r0	robot_status_t" || fail "STATUS_r0 is not shown as robot_status_t"

# The fleet view (its frame: SpyLauncher puts it at 260,80, 1000x700) must show the map and
# both robots: pixels of their colours (FleetView.ROBOT_COLORS 0 and 1).
view="$tmp/view.png"
convert "$tmp/screen.png" -crop 1000x700+260+80 +repage "$view"
red="$(convert "$view" -alpha off -fuzz 6% -fill red1 -opaque "rgb(230,60,60)" -fill black +opaque red1 \
        -format "%[fx:round(mean.r*w*h)]" info:)"
blue="$(convert "$view" -alpha off -fuzz 6% -fill blue1 -opaque "rgb(40,140,240)" -fill black +opaque blue1 \
        -format "%[fx:round(mean.b*w*h)]" info:)"
map="$(convert "$view" -alpha off -fuzz 2% -fill white -opaque white -fill black +opaque white \
        -format "%[fx:round(mean*w*h)]" info:)"
echo "fleet view pixels: robot r0 $red, robot r1 $blue, free map $map"
[ "$red" -gt 150 ] || fail "robot r0 is not drawn ($red pixels)"
[ "$blue" -gt 150 ] || fail "robot r1 is not drawn ($blue pixels)"
[ "$map" -gt 20000 ] || fail "no map in the fleet view ($map white pixels)"
echo "OK"
