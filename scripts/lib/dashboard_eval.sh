#!/usr/bin/env bash
# scripts/eval dashboard-log: records a 30 s classroom run (4 agents, lockstep at 10x) with
# fleet-log, checks it with fleet-logstat, replays it once at 1x into a second fleet-log
# recording (how many messages survive LCM over loopback multicast), and draws it with
# fleet-render --plots. Everything inside scripts/isolated. Last line: one JSON object.
set -euo pipefail
root="$1"; bin="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$root/scripts/isolated" bash -c '
  set -euo pipefail
  root="$1"; bin="$2"; tmp="$3"
  mkdir -p "$tmp/run" "$tmp/rec" "$tmp/replay"
  "$root/scripts/fleet-log" --dir "$tmp/rec" --name class >"$tmp/rec/out.txt" 2>&1 &
  rec=$!
  sleep 0.3
  "$root/scripts/lib/run_fleet.sh" --bin "$bin" --world classroom --robots 4 --duration 30 --seed 1 \
    --out "$tmp/run" >"$tmp/run/out.txt" 2>&1
  kill -TERM "$rec"; wait "$rec" || true
  log="$(sed -n "s/^wrote: //p" "$tmp/rec/out.txt" | head -1)"
  cp "$log" "$tmp/class.lcmlog"
  "$root/scripts/fleet-log" --dir "$tmp/replay" --name replay >"$tmp/replay/out.txt" 2>&1 &
  rep=$!
  sleep 0.5
  "$root/scripts/fleet-replay" "$tmp/class.lcmlog" --speed 1 >/dev/null 2>&1
  sleep 0.5
  kill -TERM "$rep"; wait "$rep" || true
  cp "$(sed -n "s/^wrote: //p" "$tmp/replay/out.txt" | head -1)" "$tmp/replayed.lcmlog"' eval "$root" "$bin" "$tmp"
"$bin/fleet-logstat" --json --clock msg "$tmp/class.lcmlog" >"$tmp/stat.json" || true
"$bin/fleet-logstat" --json --clock msg "$tmp/replayed.lcmlog" >"$tmp/replayed.json" || true
"$bin/fleet-render" "$tmp/class.lcmlog" --world classroom --out "$tmp/run.png" --plots "$tmp/plots.png" --json \
  >"$tmp/render.json" 2>/dev/null
python3 - "$tmp" <<'PY'
import json, sys
t = sys.argv[1]
s = json.loads(open(t + "/stat.json").read().splitlines()[-1])
r = json.loads(open(t + "/replayed.json").read().splitlines()[-1])
f = json.loads(open(t + "/render.json").read().splitlines()[-1])
rates = {c: round(v["rate_hz"], 2) for c, v in s["channels"].items() if c.endswith("_r0") or c == "SIM_CLOCK"}
lost = s["events"] - r["events"]
out = {"recorded_events": s["events"], "channels": s["num_channels"], "decode_failures": s["decode_failures"],
       "gaps": s["gaps"], "sim_rates_hz_r0": rates, "replay_1x_events": r["events"],
       "replay_1x_loss_fraction": round(lost / max(1, s["events"]), 4),
       "robots": f["robots"]}
print(json.dumps(out))
PY
