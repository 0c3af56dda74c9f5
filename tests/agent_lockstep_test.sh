#!/usr/bin/env bash
# fleet-sim in lockstep with one fleet-agent per robot (separate processes, real UDP
# multicast inside a private network namespace): every robot must localize globally
# on sonar alone, from no initial guess, and reach at least one patrol goal (the
# navigator only drives to goals while the localizer says localized).
set -euo pipefail
bin="$1"; root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$bin/sim-map" --world classroom --out "$tmp/map.yaml"
"$root/scripts/isolated" bash -c '
  set -euo pipefail
  bin="$1"; tmp="$2"; pids=()
  trap '"'"'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true'"'"' EXIT
  for id in r0 r1 r2; do
    "$bin/fleet-agent" --robot "$id" --map "$tmp/map.yaml" --seed 3 --patrol-random 10 2>"$tmp/$id.log" &
    pids+=($!)
  done
  "$bin/fleet-sim" --world classroom --robots 3 --lockstep --speed 10 --duration 90 --seed 3 --quiet \
    --summary "$tmp/summary.txt"
  for p in "${pids[@]}"; do kill -TERM "$p"; done
  wait' run "$bin" "$tmp"
cat "$tmp/summary.txt" "$tmp"/r*.log
fail=0
for id in r0 r1 r2; do
  line="$(grep "goals reached" "$tmp/$id.log" || true)"
  [ -n "$line" ] || { echo "FAIL: $id did not report"; fail=1; }
  goals="$(sed -n 's/.*: \([0-9]*\) goals reached.*/\1/p' <<<"$line")"
  [ "${goals:-0}" -ge 1 ] || { echo "FAIL: $id reached no goal"; fail=1; }
done
exit $fail
