#!/usr/bin/env bash
# scripts/lib/demo_pipeline.sh --bin BIN_DIR --out DIR [--world NAME] [--robots N] [--tasks T]
#                              [--seed S] [--map rig|truth] [--agent-calibration on|off]
# scripts/demo's work once everything is built (scripts/demo installs and builds first; the
# test multiprocess.demo_pipeline runs this directly). See scripts/demo --help.
# The fleet robots have the TRUE wheels and sonar mounts of the robot the rig calibrates
# (fleet-sim --true-like calibration-eval:ref) and each is served that calibration as its
# own, and takes no task until it has applied it (fleet-agent --require-calibration);
# --agent-calibration off starts the agents with --no-calibration (nominal parameters),
# to measure what the calibration buys (docs/calibration.md, scripts/eval agent-calibration).
# Env DEMO_REUSE_RIG=1: keep OUT/rig from an earlier run of the same world and seed (the rig
# stage is the same for both settings).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
log() { echo "[sonarfleet] $*" >&2; }

bin="" world=classroom robots=4 tasks=12 out="" seed=1 map=rig agent_calibration=on
while [ $# -gt 0 ]; do
  case "$1" in -h|--help) sed -n '2,14p' "$ROOT/scripts/demo" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
  [ $# -ge 2 ] || { echo "demo: '$1' needs a value (see --help)" >&2; exit 2; }
  case "$1" in
    --world) world="$2" ;; --robots) robots="$2" ;; --tasks) tasks="$2" ;;
    --out) out="$2" ;; --seed) seed="$2" ;; --map) map="$2" ;; --bin) bin="$2" ;;
    --agent-calibration) agent_calibration="$2" ;;
    *) echo "demo: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift 2
done
[[ "$robots" =~ ^[0-9]+$ ]] && [ "$robots" -ge 1 ] || { echo "demo: --robots needs a positive integer" >&2; exit 2; }
[[ "$tasks" =~ ^[0-9]+$ ]] && [ "$tasks" -ge 1 ] || { echo "demo: --tasks needs a positive integer" >&2; exit 2; }
[[ "$seed" =~ ^[0-9]+$ ]] || { echo "demo: --seed needs a non-negative integer" >&2; exit 2; }
case "$map" in rig|truth) ;; *) echo "demo: --map must be rig or truth, not '$map'" >&2; exit 2 ;; esac
case "$agent_calibration" in on|off) ;; *) echo "demo: --agent-calibration must be on or off" >&2; exit 2 ;; esac

[ -n "$bin" ] && [ -x "$bin/rig-sim" ] || { echo "demo: --bin must be the build's bin directory" >&2; exit 2; }
[ -n "$out" ] || { echo "demo: --out DIR is required" >&2; exit 2; }
mkdir -p "$out"
out="$(cd "$out" && pwd)"
bin="$(cd "$bin" && pwd)"
rig="$out/rig"
rm -rf "$out/fleet"

if [ "${DEMO_REUSE_RIG:-0}" = 1 ] && [ -s "$rig/ref.calibration.yaml" ] && [ -s "$rig/sonar-map.yaml" ]; then
  log "1/3 the rig: reusing $rig (DEMO_REUSE_RIG=1)"
else
  log "1/3 the rig: calibration drive in the calibration room, then a survey of '$world' (simulated, recorded as LCM logs)"
  "$ROOT/scripts/lib/rig_pipeline.sh" "$bin" "$rig" "$world" "$seed"
fi

fleet_map=(--map "$rig/sonar-map.yaml" --calibration "$rig/ref.calibration.yaml")
if [ "$map" = truth ]; then
  "$bin/sim-map" --world "$world" --out "$rig/truth-map.yaml" >/dev/null
  fleet_map=(--map "$rig/truth-map.yaml" --calibration "$rig/ref.calibration.yaml")
fi
log "2/3 the fleet: fleet-server, the rig's upload, $robots agents localizing globally, $tasks tasks (fleet-sim in lockstep)"
agent_args=--require-calibration; [ "$agent_calibration" = on ] || agent_args=--no-calibration
FLEET_RUN_LOG_CHANNELS='.*' FLEET_RUN_AGENT_ARGS="$agent_args" "$ROOT/tests/fleet_run.sh" "$bin" "$ROOT" \
  --world "$world" --robots "$robots" --tasks "$tasks" --seed "$seed" "${fleet_map[@]}" \
  --fleet-true-like calibration-eval:ref --max-sim-s 900 --max-wall-s 600 --out "$out/fleet" \
  >"$out/fleet.json" 2>"$out/fleet.log" || { tail -n 30 "$out/fleet.log" >&2; exit 1; }
mv "$out/fleet/events.lcmlog" "$out/run.lcmlog"

log "3/3 the summary and the picture"
"$bin/fleet-render" "$out/run.lcmlog" --world "$world" --out "$out/run.png" 2>"$out/render.log" ||
  { cat "$out/render.log" >&2; exit 1; }
"$bin/fleet-render" "$out/run.lcmlog" --world "$world" --json 2>/dev/null | tail -n 1 >"$out/render.json" || true
python3 "$ROOT/scripts/lib/demo_summary.py" "$rig" "$out" "$map" | tee "$out/summary.txt" >&2
echo "wrote: $out/summary.txt"
echo "wrote: $out/run.lcmlog"
echo "wrote: $out/run.png"
echo "wrote: $rig/ref.calibration.yaml"
echo "wrote: $rig/sonar-map.yaml"
echo "wrote: $rig/sonar-map.bt"
echo "wrote: $rig/calibration.lcmlog"
echo "wrote: $rig/survey.lcmlog"
echo "wrote: $out/fleet"
