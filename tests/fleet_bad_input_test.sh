#!/usr/bin/env bash
# multiprocess.fleet_bad_input: fleet-server and one fleet-agent (no simulator: both on the
# wall clock) inside a private network namespace get random, truncated and oversized LCM
# messages, a signed task and a directive with a flipped byte, replays of both
# (tests/fleet_bad_input.py), and NaN and out-of-map goals from fleetctl. Both must keep
# running, exit cleanly on SIGTERM, and count what they rejected in their final stderr line.
set -euo pipefail
bin="$1"; root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$bin/sim-map" --world classroom --out "$tmp/map.yaml" >/dev/null
"$bin/fleetctl" keygen --out "$tmp/keys.yaml" >/dev/null
"$root/scripts/isolated" bash -c '
  set -uo pipefail
  bin="$1"; root="$2"; tmp="$3"; pids=()
  trap '"'"'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done'"'"' EXIT
  "$bin/fleet-server" --map "$tmp/map.yaml" --fleet-key "$tmp/keys.yaml" --db "$tmp/fleet.db" 2>"$tmp/server.log" &
  server=$!; pids+=($server)
  "$bin/fleet-agent" --robot r0 --map "$tmp/map.yaml" --fleet-key "$tmp/keys.yaml" 2>"$tmp/agent.log" &
  agent=$!; pids+=($agent)
  python3 "$root/tests/fleet_bad_input.py" 30 >"$tmp/bad.log" 2>&1 &
  bad=$!
  sleep 1
  for attempt in 1 2 3; do
    "$bin/fleetctl" submit --id ok --x 2 --y 2 --key "$tmp/keys.yaml" >>"$tmp/fleetctl.log" 2>&1 && break
  done
  "$bin/fleetctl" submit --id nan-goal --x nan --y 2 --key "$tmp/keys.yaml" >>"$tmp/fleetctl.log" 2>&1
  "$bin/fleetctl" submit --id far-goal --x 500 --y 2 --key "$tmp/keys.yaml" >>"$tmp/fleetctl.log" 2>&1
  wait "$bad"; echo "bad_input_rc=$?" >>"$tmp/bad.log"
  sleep 1
  alive=0; kill -0 "$server" && kill -0 "$agent" && alive=1
  echo "alive=$alive" >>"$tmp/bad.log"
  kill -TERM "$server" "$agent"
  wait "$server"; echo "server_rc=$?" >>"$tmp/bad.log"
  wait "$agent"; echo "agent_rc=$?" >>"$tmp/bad.log"
  exit 0' run "$bin" "$root" "$tmp"
cat "$tmp/bad.log" "$tmp/fleetctl.log"
server_line="$(grep "stopping" "$tmp/server.log" || true)"; agent_line="$(tail -n1 "$tmp/agent.log")"
echo "$server_line"; echo "$agent_line"
fail=0
for want in bad_input_rc=0 alive=1 server_rc=0 agent_rc=0; do
  grep -qx "$want" "$tmp/bad.log" || { echo "FAIL: want $want"; fail=1; }
done
count() { sed -n "s/.*[ ;]$1=\([0-9]*\).*/\1/p" <<<"$2" | head -n1; }
for key in malformed replayed outside_map; do
  [ "$(count "$key" "$server_line")" -ge 1 ] 2>/dev/null || { echo "FAIL: server counted no '$key'"; fail=1; }
done
grep -q "nan-goal: rejected\|nan" "$tmp/fleetctl.log" || { echo "FAIL: the NaN goal was not refused"; fail=1; }
for key in malformed; do
  [ "$(count "$key" "$agent_line")" -ge 1 ] 2>/dev/null || { echo "FAIL: agent counted no '$key'"; fail=1; }
done
grep -Eq "replayed=[1-9]|bad_signature=[1-9]|robot_id_mismatch=[1-9]" <<<"$agent_line" ||
  { echo "FAIL: agent counted no replayed or forged directive"; fail=1; }
exit $fail
