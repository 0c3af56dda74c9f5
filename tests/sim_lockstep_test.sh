#!/usr/bin/env bash
# Lockstep determinism across processes: fleet-sim --lockstep with two wandering drivers
# (separate processes, real UDP multicast), run twice with the same seed, must end with
# the same poses; a third run with another seed must not. Each run lives in its own
# network namespace (scripts/isolated). The poses come from fleet-sim's --summary.
set -euo pipefail
bin="$1"; root="$2"
run() {
  "$root/scripts/isolated" bash -c '
    set -euo pipefail
    bin="$1"; seed="$2"; pids=()
    trap '"'"'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true'"'"' EXIT
    for id in r0 r1; do "$bin/sim-wander" --robot "$id" --seed "$seed" 2>/dev/null & pids+=($!); done
    "$bin/fleet-sim" --world classroom --robots 2 --lockstep --speed 10 --duration 20 --seed "$seed" --quiet --summary "$3"
    ' run "$bin" "$1" "$2"
}
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
run 5 "$tmp/a"; run 5 "$tmp/b"; run 6 "$tmp/c"
cat "$tmp/a"
# Both robots must actually have driven, or equality would prove nothing.
awk '!/^#/ { if ($5 < 1.0) { print "FAIL: " $1 " drove only " $5 " m"; bad = 1 } } END { exit bad }' "$tmp/a"
cmp "$tmp/a" "$tmp/b" || { echo "FAIL: same seed, different runs"; diff "$tmp/a" "$tmp/b"; exit 1; }
if cmp -s "$tmp/a" "$tmp/c"; then echo "FAIL: another seed gave the same run"; exit 1; fi
echo "lockstep runs are reproducible"
