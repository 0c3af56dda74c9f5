#!/usr/bin/env bash
# scripts/fleet-log and scripts/fleet-replay, end to end inside one private network
# namespace: a short lockstep run (2 agents) is recorded by lcm-logger and by fleet-log,
# replayed twice with fleet-replay while fleet-log records each replay, and every
# recording is re-run offline with fleet-replay --agent (fleet-agent --replay). The two
# replays must give identical trajectories, and the same as the original recording.
set -euo pipefail
bin="$1"; root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$root/scripts/isolated" bash -c '
  set -euo pipefail
  root="$1"; bin="$2"; tmp="$3"
  mkdir -p "$tmp/orig" "$tmp/live" "$tmp/r1" "$tmp/r2"
  "$root/scripts/fleet-log" --dir "$tmp/live" --name live --duration 25 --exclude "PARTICLES_.*" \
    >"$tmp/live/out.txt" 2>&1 &
  livepid=$!
  sleep 0.3
  "$root/scripts/lib/run_fleet.sh" --bin "$bin" --world classroom --robots 2 --duration 12 --seed 3 \
    --speed 5 --out "$tmp/orig" >"$tmp/orig/run.txt" 2>&1
  kill -TERM "$livepid" 2>/dev/null || true
  wait "$livepid" || true
  for r in r1 r2; do
    "$root/scripts/fleet-log" --dir "$tmp/$r" --name replay --channels "SONAR_.*|ODOM_.*|GROUND_TRUTH_.*" \
      >"$tmp/$r/out.txt" 2>&1 &
    pid=$!
    sleep 0.5
    # Only what the offline agent reads, slowly: on a loaded machine LCM drops bursts of a
    # 10x lockstep recording played back whole (fleet-logstat shows it).
    "$root/scripts/fleet-replay" "$tmp/orig/run.lcmlog" --speed 0.5 --no-ground-truth \
      --channels "SONAR_r0|ODOM_r0|GROUND_TRUTH_r0" 2>/dev/null
    sleep 0.5
    kill -TERM "$pid"
    wait "$pid" || true
  done' test "$root" "$bin" "$tmp"

for d in live r1 r2; do
  cat "$tmp/$d/out.txt"
  grep -q "^wrote: " "$tmp/$d/out.txt" || fail "fleet-log wrote nothing in $d"
done
live="$(sed -n 's/^wrote: //p' "$tmp/live/out.txt" | head -1)"
r1="$(sed -n 's/^wrote: //p' "$tmp/r1/out.txt" | head -1)"
r2="$(sed -n 's/^wrote: //p' "$tmp/r2/out.txt" | head -1)"
[[ "$(basename "$live")" =~ ^live-[0-9]{8}-[0-9]{6}[.]lcmlog$ ]] || fail "not a dated file name: $live"

stat_json() { "$bin/fleet-logstat" --json "$1" | tail -1; }
count() { python3 -c 'import json,sys; d=json.loads(sys.argv[1]); print(d["channels"].get(sys.argv[2],{}).get("count",0))' "$1" "$2"; }
orig_json="$(stat_json "$tmp/orig/run.lcmlog")"
live_json="$(stat_json "$live")"
r1_json="$(stat_json "$r1")"
r2_json="$(stat_json "$r2")"
for j in "$orig_json" "$live_json" "$r1_json" "$r2_json"; do
  python3 -c 'import json,sys; d=json.loads(sys.argv[1]); sys.exit(d["decode_failures"] != 0)' "$j" ||
    fail "decode failures: $j"
done
# The filters did what they say.
[ "$(count "$live_json" PARTICLES_r0)" -eq 0 ] || fail "fleet-log --exclude kept PARTICLES_r0"
[ "$(count "$live_json" STATUS_r0)" -gt 0 ] || fail "fleet-log recorded no STATUS_r0"
[ "$(count "$r1_json" GROUND_TRUTH_r0)" -eq 0 ] || fail "fleet-replay --no-ground-truth played GROUND_TRUTH_r0"
[ "$(count "$r1_json" SONAR_r1)" -eq 0 ] || fail "fleet-replay --channels played SONAR_r1"
[ "$(count "$r1_json" STATUS_r0)" -eq 0 ] || fail "fleet-log --channels kept STATUS_r0"
# Every sonar and odometry message of r0 came through both replays.
for c in SONAR_r0 ODOM_r0; do
  o="$(count "$orig_json" "$c")"; a="$(count "$r1_json" "$c")"; b="$(count "$r2_json" "$c")"
  echo "$c: recorded $o, replay 1 $a, replay 2 $b"
  [ "$o" -gt 100 ] || fail "only $o messages on $c in the original"
  [ "$a" -eq "$o" ] && [ "$b" -eq "$o" ] || fail "$c lost messages in a replay"
done

for log in "$tmp/orig/run.lcmlog" "$r1" "$r2"; do
  "$root/scripts/fleet-replay" "$log" --agent r0 --map "$tmp/orig/sonar-map.yaml" --out "$log.r0.txt" --seed 7 2>&1 | tail -1
done
# The header line names the log; the numbers below it must be the same.
for f in "$tmp/orig/run.lcmlog.r0.txt" "$r1.r0.txt" "$r2.r0.txt"; do grep -v '^#' "$f" >"$f.body"; done
n="$(wc -l <"$tmp/orig/run.lcmlog.r0.txt.body")"
[ "$n" -gt 40 ] || fail "offline localization made only $n updates"
cmp -s "$r1.r0.txt.body" "$r2.r0.txt.body" || fail "the two replays gave different trajectories"
cmp -s "$tmp/orig/run.lcmlog.r0.txt.body" "$r1.r0.txt.body" || fail "a replay gave a different trajectory than the recording"
# The pictures of the run: fleet-render --plots, and its figures as JSON.
"$bin/fleet-render" "$tmp/orig/run.lcmlog" --world classroom --out "$tmp/run.png" --plots "$tmp/plots.png" --json \
  >"$tmp/render.json" 2>/dev/null || fail "fleet-render failed"
[ -s "$tmp/run.png" ] && [ -s "$tmp/plots.png" ] || fail "fleet-render wrote no PNG"
python3 -c '
import json, sys
d = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
assert d["undecodable"] == 0, d
for r in ("r0", "r1"):
    s = d["robots"][r]
    assert 0.0 < s["no_echo_rate"] < 0.6, s            # the sonar model: some, not most, readings lost
    assert 0.0 <= s["localized_fraction"] <= 1.0, s
print("fleet-render figures:", d)' "$tmp/render.json" || fail "fleet-render --json figures"
echo "OK: $n updates, identical in the recording and both replays"
