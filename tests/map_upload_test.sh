#!/usr/bin/env bash
# Issue 5 items 1 and 5: the map's way from the rig to the robots, as separate processes over
# real UDP multicast in a private network namespace (scripts/isolated). fleet-server starts
# with no map and an empty --db; a fleet-agent starts without --map and waits; the rig
# uploads (calibration-rig upload) and must see version 1 served; the agent must fetch it
# (verified against the server key) and localize globally on it; a second upload must become
# version 2 and be taken by the localized agent without losing its localization; a server
# restarted without --map must serve version 2 from the database; fleetctl map list and
# download must show and give back the stored versions.
# tests/map_upload_test.sh BIN ROOT [WORLD]: the last line is ONE JSON object with the figures
# (scripts/eval map-upload): upload_s (rig: proposal until MAP_MANIFEST shows it, wall),
# localized_s (wall, from the served map to the agent localized on it), payload bytes, chunks.
set -euo pipefail
bin="$1"; root="$2"; world="${3:-classroom}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$bin/sim-map" --world "$world" --out "$tmp/map.yaml" >/dev/null
"$bin/fleetctl" keygen --out "$tmp/keys.yaml" >/dev/null
cat >"$tmp/cal.yaml" <<'CAL'
format_version: 1
robot_id: r0
model: default
calibrated_utime: 1700000000000000
description: "map_upload_test"
sonars:
  - {index: 0, x_m: 0.15, y_m: 0.0, theta_deg: 0.0, std_x_m: 0.001, std_y_m: 0.001, std_theta_deg: 0.1, num_measurements: 400, rms_error_m: 0.02}
CAL
set +e
"$root/scripts/isolated" bash -c '
  set -uo pipefail
  bin="$1"; tmp="$2"; world="$3"; pids=()
  now() { date +%s.%N; }
  trap '"'"'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true'"'"' EXIT
  fail() { echo "FAIL: $*"; exit 1; }
  keys="$tmp/keys.yaml"; db="$tmp/fleet.db"
  "$bin/fleet-sim" --world "$world" --robots 1 --lockstep --speed 8 --duration 600 --seed 4 --quiet \
    2>"$tmp/sim.log" &
  pids+=($!)
  "$bin/fleet-server" --fleet-key "$keys" --db "$db" --report-period 5 2>"$tmp/server.log" &
  server=$!; pids+=($server)
  "$bin/fleet-agent" --robot r0 --fleet-key "$keys" --seed 4 --patrol-random 6 2>"$tmp/agent.log" &
  agent=$!; pids+=($agent)
  sleep 1
  t0=$(now)
  "$bin/calibration-rig" upload --server-key "$keys" --map "$tmp/map.yaml" --description "$world v1" \
    --timeout-s 60 --json >"$tmp/upload1.txt" 2>&1 || { cat "$tmp/upload1.txt"; fail "first upload"; }
  t1=$(now)
  grep -q "\"map_version\": 1," "$tmp/upload1.txt" || fail "first upload not version 1: $(cat "$tmp/upload1.txt")"
  localized() { "$bin/fleetctl" robots --json --listen-s 1 2>/dev/null | grep -q "\"localization\": \"localized\""; }
  for i in $(seq 1 150); do localized && break; sleep 1; done
  localized || fail "the agent did not localize on the served map"
  t2=$(now)
  "$bin/calibration-rig" upload --server-key "$keys" --map "$tmp/map.yaml" --description "$world v2" \
    --calibration "$tmp/cal.yaml" --timeout-s 90 >"$tmp/upload2.txt" 2>&1 || { cat "$tmp/upload2.txt"; fail "second upload"; }
  grep -q "served as version 2" "$tmp/upload2.txt" || fail "second upload not version 2"
  grep -q "calibration of r0 (calibrated_utime 1700000000000000) is served" "$tmp/upload2.txt" ||
    fail "the calibration was not served"
  for i in $(seq 1 90); do grep -q "map version 2 taken" "$tmp/agent.log" && break; sleep 1; done
  grep -q "map version 2 taken (localization localized kept)" "$tmp/agent.log" ||
    fail "the agent did not take version 2 while localized"
  sleep 2
  localized || fail "the agent lost its localization with version 2"
  "$bin/fleetctl" map list --db "$db" >"$tmp/list.txt" || fail "map list"
  grep -q "^2 " "$tmp/list.txt" || fail "map list shows no version 2: $(cat "$tmp/list.txt")"
  grep -q "served: version 2" "$tmp/list.txt" || fail "map list: not serving version 2"
  "$bin/fleetctl" map download --key "$keys" --out "$tmp/served.yaml" >/dev/null || fail "download of the served map"
  "$bin/fleetctl" map download --db "$db" --version 1 --out "$tmp/v1.yaml" --octomap "$tmp/v1.bt" >/dev/null ||
    fail "download of stored version 1"
  [ -s "$tmp/v1.bt" ] || fail "no OctoMap of version 1"
  kill -9 "$server"; wait "$server" 2>/dev/null
  "$bin/fleet-server" --fleet-key "$keys" --db "$db" --report-period 5 2>"$tmp/server2.log" &
  pids+=($!)
  for i in $(seq 1 20); do grep -q "map version 2 (stored" "$tmp/server2.log" && break; sleep 0.5; done
  grep -q "map version 2 (stored" "$tmp/server2.log" || fail "the restarted server does not serve version 2"
  "$bin/calibration-rig" upload --server-key "$keys" --calibration "$tmp/cal.yaml" --timeout-s 10 >"$tmp/upload3.txt" 2>&1 ||
    fail "the restarted server does not serve the stored calibration: $(cat "$tmp/upload3.txt")"
  "$bin/fleetctl" map list >"$tmp/list2.txt"
  grep -q "served: version 2" "$tmp/list2.txt" || fail "restarted server: $(cat "$tmp/list2.txt")"
  payload=$(sed -n "s/^1 .* \([0-9]*\) B .* B .*/\1/p" "$tmp/list.txt")
  chunks=$(sed -n "s/.*\"chunks_sent\": \([0-9]*\).*/\1/p" "$tmp/upload1.txt")
  printf "{\"world\": \"%s\", \"upload_s\": %.2f, \"localized_s\": %.2f, \"payload_bytes\": %s, \"chunks\": %s, \"version2_taken_localized\": true, \"restart_serves_newest\": true}\n" \
    "$world" "$(echo "$t1 - $t0" | bc)" "$(echo "$t2 - $t1" | bc)" "${payload:-0}" "${chunks:-0}" >"$tmp/figures.json"
  echo "OK"
' run "$bin" "$tmp" "$world"
rc=$?
set -e
for f in upload1.txt upload2.txt list.txt server.log server2.log agent.log; do
  echo "== $f"; tail -n 15 "$tmp/$f" 2>/dev/null || true
done
[ $rc -eq 0 ] && cat "$tmp/figures.json"
exit $rc
