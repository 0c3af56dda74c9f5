#!/usr/bin/env bash
# bench/server_scale.sh BIN ROOT [--robots "50 100 200 400 800 1600"] [--world office]
#                      [--warmup-s 3] [--window-s 10] [--task-rate-hz 1] [--server-core 0] [--load-core 1]
# Server-scale benchmark (issue 5 item 10, docs/server-scale.md): for each N, one fleet-server
# (SQLite --db, pinned to one core with taskset) and fleet-load simulating N robots (STATUS at
# 10 Hz, HEARTBEAT at 1 Hz, signed tasks), both inside ONE private network namespace
# (scripts/isolated: UDP multicast never leaves it). fleet-load judges whether the server
# handled N (tools/load/verdict.h); a robot the server reports "silent" also fails the run.
# The ramp stops after two sizes in a row are not handled. Prints ONE JSON object on its last
# line: robots_at_10hz (largest N handled), cpu_pct_per_robot and rss_mb there, and the ramp.
set -euo pipefail
bin="$1"; root="$2"; shift 2
sizes="50 100 200 400 800 1600"; world=office; warmup=3; window=10; task_rate=1; server_core=0; load_core=1
while [ $# -gt 0 ]; do
  case "$1" in
    --robots) sizes="$2";; --world) world="$2";; --warmup-s) warmup="$2";; --window-s) window="$2";;
    --task-rate-hz) task_rate="$2";; --server-core) server_core="$2";; --load-core) load_core="$2";;
    *) echo "server_scale.sh: unknown flag '$1'" >&2; exit 2;;
  esac
  shift 2
done
for n in $sizes; do [[ "$n" =~ ^[0-9]+$ ]] || { echo "server_scale.sh: --robots: '$n' is not a count" >&2; exit 2; }; done
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$bin/sim-map" --world "$world" --out "$tmp/map.yaml" >/dev/null
"$bin/fleetctl" keygen --out "$tmp/keys.yaml" >/dev/null

"$root/scripts/isolated" bash -c '
  set -uo pipefail
  bin="$1"; tmp="$2"; sizes="$3"; warmup="$4"; window="$5"; task_rate="$6"; server_core="$7"; load_core="$8"
  server=""
  trap '"'"'[ -z "$server" ] || kill "$server" 2>/dev/null || true'"'"' EXIT
  misses=0
  for n in $sizes; do
    log="$tmp/server-$n.log"
    taskset -c "$server_core" "$bin/fleet-server" --map "$tmp/map.yaml" --fleet-key "$tmp/keys.yaml" \
      --db "$tmp/fleet-$n.db" --report-period 1000 2>"$log" &
    server=$!
    # Ready once it says how many tasks it loaded (its LCM subscriptions exist then; building the
    # costmap and landmark tables takes seconds on a busy core), then 1 s more: it listens for a
    # SIM_CLOCK for 1 s before it ticks on the wall clock.
    for _ in $(seq 300); do grep -q "tasks loaded" "$log" && break; sleep 0.1; done
    sleep 1
    line="$(taskset -c "$load_core" "$bin/fleet-load" --robots "$n" --map "$tmp/map.yaml" \
      --fleet-key "$tmp/keys.yaml" --server-pid "$server" --warmup-s "$warmup" --window-s "$window" \
      --task-rate-hz "$task_rate" 2>"$tmp/load-$n.log" | tail -n 1)"
    sleep 1  # what is still queued at the server is not lost: give it a second
    kill "$server" 2>/dev/null; wait "$server" 2>/dev/null; server=""
    silent="$(grep -c "is silent" "$log" || true)"
    received="$(grep "stopping; events" "$log" | grep -o "status_received=[0-9]*" | cut -d= -f2 || true)"
    echo "{\"silent\": ${silent:-0}, \"status_received\": ${received:-0}, \"load\": ${line:-null}}" >>"$tmp/ramp.jsonl"
    echo "server-scale: N=$n silent=$silent $line" >&2
    case "$line" in *"\"handled\": true"*) [ "${silent:-0}" -eq 0 ] && misses=0 || misses=$((misses + 1)) ;;
      *) misses=$((misses + 1)) ;; esac
    [ "$misses" -lt 2 ] || break
  done
' isolated "$bin" "$tmp" "$sizes" "$warmup" "$window" "$task_rate" "$server_core" "$load_core"

python3 - "$tmp/ramp.jsonl" "$world" "$window" <<'PY'
import json, sys
ramp = []
for line in open(sys.argv[1]):
    r = json.loads(line)
    load = r["load"] or {"robots": None, "handled": False, "reasons": ["no_report"]}
    reasons = list(load.get("reasons", []))
    if r["silent"] > 0:
        reasons.append("robots_silent")
    # Status reports the server's handler never saw (LCM queue overflow or socket drops).
    sent = load.get("statuses_sent_total", 0)
    load["status_received"] = r["status_received"]
    load["status_lost"] = max(0, sent - r["status_received"])
    load["status_lost_pct"] = round(100.0 * load["status_lost"] / sent, 3) if sent else None
    if sent and load["status_lost"] > 0.001 * sent:
        reasons.append("status_lost")
    load["handled"] = not reasons
    load["reasons"] = reasons
    load["silent_robots"] = r["silent"]
    ramp.append(load)
ok = [r for r in ramp if r["handled"]]
best = max(ok, key=lambda r: r["robots"]) if ok else None
out = {
    "robots_at_10hz": best["robots"] if best else 0,
    "cpu_pct_per_robot": round(best["cpu_pct"] / best["robots"], 4) if best else None,
    "rss_mb": best["rss_mb"] if best else None,
    "cpu_pct": best["cpu_pct"] if best else None,
    "floor": 200,
    "world": sys.argv[2],
    "window_s": float(sys.argv[3]),
    "first_not_handled": next(({"robots": r["robots"], "reasons": r["reasons"]} for r in ramp if not r["handled"]), None),
    "ramp": [{k: r.get(k) for k in ("robots", "handled", "reasons", "cpu_pct", "rss_mb", "server_drops",
              "server_rx_queue_max_kb", "server_wait_pct", "status_lost", "status_lost_pct", "directive_hz_min", "directive_gap_max_s", "tasks_done",
              "assign_latency_max_s", "done_latency_p99_s", "loadgen_drops")} for r in ramp],
}
print(json.dumps(out))
PY
