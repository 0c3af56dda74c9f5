#!/usr/bin/env bash
# fleet-sim and a client as separate processes over real UDP multicast, inside a private
# network namespace: the client must see odometry, sonar and ground truth from every
# robot, and a drive command must move its robot (and only it).
set -euo pipefail
bin="$1"
[ "${SONARFLEET_ISOLATED:-}" = "1" ] || { echo "run through scripts/isolated" >&2; exit 2; }
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true' EXIT
"$bin/fleet-sim" --world classroom --robots 4 --speed 2 --quiet &
pids+=($!)
"$bin/sim-probe" --robots r0,r1,r2,r3 --drive r1 --timeout 30 --min-move 0.4
