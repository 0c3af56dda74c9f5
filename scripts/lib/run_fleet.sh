#!/usr/bin/env bash
# Runs inside scripts/isolated: lcm-logger, fleet-sim --lockstep and one sim-wander per
# robot; returns when the simulation's duration is over. Every process it started is
# stopped on exit, also on failure.
set -euo pipefail
bin="" world="" robots=4 duration=60 seed=1 out="" speed=10 driver=agent
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;; --world) world="$2"; shift 2 ;; --robots) robots="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;; --seed) seed="$2"; shift 2 ;; --out) out="$2"; shift 2 ;;
    --speed) speed="$2"; shift 2 ;; --driver) driver="$2"; shift 2 ;;
    *) echo "run_fleet: unknown option $1" >&2; exit 2 ;;
  esac
done
[ "${SONARFLEET_ISOLATED:-}" = "1" ] || { echo "run_fleet: run me through scripts/isolated" >&2; exit 2; }

pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT

lcm-logger --quiet --force "$out/run.lcmlog" &
pids+=($!)
# Robot ids come from the world file, in order.
ids=$("$bin/fleet-sim" --world "$world" --robots "$robots" --list-robots)
if [ "$driver" = agent ]; then
  # The map the agents localize and plan on: the world as a sonar sees it (until the
  # calibration rig builds one from real sonar readings).
  "$bin/sim-map" --world "$world" --out "$out/sonar-map.yaml"
fi
for id in $ids; do
  if [ "$driver" = agent ]; then
    "$bin/fleet-agent" --robot "$id" --map "$out/sonar-map.yaml" --seed "$seed" --patrol-random 20 \
      2>>"$out/agents.log" &
  else
    "$bin/sim-wander" --robot "$id" --world "$world" --seed "$seed" 2>>"$out/wander.log" &
  fi
  pids+=($!)
done
sleep 0.5  # let the logger subscribe before the first message
"$bin/fleet-sim" --world "$world" --robots "$robots" --seed "$seed" --lockstep --speed "$speed" --duration "$duration" \
  --summary "$out/summary.txt" \
  2> >(tee "$out/fleet-sim.log" >&2)
sleep 0.3  # let the logger write the last messages
