#!/usr/bin/env bash
# tests/fleet_log_rotation_test.sh BIN ROOT
# Issue 6 item 3: scripts/fleet-log --split-mb really rotates. Inside one private network
# namespace fleet-load publishes 20 robots' STATUS (10 Hz) and HEARTBEAT (1 Hz) for 6 s while
# fleet-log records them with --split-mb 0.1 (~65 kB/s: 4+ files). Checks: at least 3 files
# (past 2 splits), none above 0.1 MB, fleet-logstat healthy on each, every STATUS fleet-load
# sent is in exactly one file (documented loss at the switches: none), and each robot's
# HEARTBEAT seq runs 1, 2, 3, ... across the files in order (nothing lost or doubled at a switch).
set -euo pipefail
bin="$1"; root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$bin/sim-map" --world classroom --out "$tmp/map.yaml" >/dev/null
export SONARFLEET_BUILD_DIR="$(cd "$bin/.." && pwd)"
"$root/scripts/isolated" bash -c '
  set -euo pipefail
  bin="$1"; root="$2"; tmp="$3"
  "$root/scripts/fleet-log" --dir "$tmp/logs" --name rot --split-mb 0.1 --channels "STATUS_.*|HEARTBEAT" \
    >"$tmp/wrote.txt" 2>"$tmp/fleet-log.err" &
  log=$!
  for _ in $(seq 50); do grep -q "recording to" "$tmp/fleet-log.err" && break; sleep 0.1; done
  sleep 0.5  # fleet-logger subscribed
  # No server listens, so fleet-load says "not handled" (exit 3): only its counts matter here.
  { "$bin/fleet-load" --robots 20 --map "$tmp/map.yaml" --task-rate-hz 0 --warmup-s 0 --window-s 6 \
    2>/dev/null || true; } | tail -n 1 >"$tmp/load.json"
  sleep 0.5
  kill -TERM "$log"  # a background job of a script ignores SIGINT
  wait "$log"
' isolated "$bin" "$root" "$tmp"
cat "$tmp/fleet-log.err" >&2
mapfile -t files < <(sed -n 's/^wrote: //p' "$tmp/wrote.txt")
echo "files: ${files[*]}" >&2
[ "${#files[@]}" -ge 3 ] || { echo "FAIL: ${#files[@]} files, want >= 3 (2 splits)"; exit 1; }
for f in "${files[@]}"; do
  size=$(stat -c %s "$f")
  [ "$size" -le 100000 ] || { echo "FAIL: $f has $size bytes > 0.1 MB"; exit 1; }
  "$bin/fleet-logstat" "$f" --json >"$f.json" || { echo "FAIL: fleet-logstat $f exit $?"; exit 1; }
done
python3 - "$tmp/load.json" "${files[@]}" <<'PY'
import json, struct, sys
load = json.loads(open(sys.argv[1]).read())
files = sys.argv[2:]
sent = load["statuses_sent_total"]
logged = 0
for f in files:
    stat = json.load(open(f + ".json"))
    assert stat["decode_failures"] == 0, f
    logged += sum(c["count"] for name, c in stat["channels"].items() if name.startswith("STATUS_"))
print(f"STATUS sent {sent}, logged {logged} in {len(files)} files", file=sys.stderr)
assert logged == sent, f"FAIL: {sent - logged} STATUS lost (documented: 0)"

def events(path):  # lcm eventlog: sync, eventnum, utime, channel len, data len, channel, data
    d = open(path, "rb").read()
    p = 0
    while p < len(d):
        sync, num, ts, cl, dl = struct.unpack(">IqqII", d[p:p + 28])
        assert sync == 0xEDA1DA01, path
        p += 28
        yield d[p:p + cl].decode(), d[p + cl:p + cl + dl]
        p += cl + dl

def heartbeat(data):  # heartbeat_t: fingerprint, utime, process, robot_id, host, pid, seq
    p = 16
    fields = []
    for _ in range(3):
        n = struct.unpack(">i", data[p:p + 4])[0]
        fields.append(data[p + 4:p + 4 + n - 1].decode())
        p += 4 + n
    pid, seq = struct.unpack(">iq", data[p:p + 12])
    return fields[1], seq

seqs = {}
for f in files:
    for channel, data in events(f):
        if channel == "HEARTBEAT":
            robot, seq = heartbeat(data)
            seqs.setdefault(robot, []).append(seq)
assert len(seqs) == 20, f"FAIL: heartbeats of {len(seqs)} robots"
for robot, s in seqs.items():
    assert s == list(range(1, len(s) + 1)), f"FAIL: {robot} heartbeat seqs {s}"
print("PASS: no STATUS lost, heartbeat seqs contiguous across the switches", file=sys.stderr)
PY
