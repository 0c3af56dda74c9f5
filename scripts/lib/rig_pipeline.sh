#!/usr/bin/env bash
# scripts/lib/rig_pipeline.sh BIN OUT WORLD SEED: the rig's part of the deployment, in
# simulation (scripts/demo step 1, scripts/eval rig-map): rig-sim records the reference
# robot's calibration and survey drives as LCM logs, then the rig's offline chain reads only
# those logs: slam --rig -> calibrate -> slam --rig with the calibrated wheels -> map with
# the calibrated mounts. Writes into OUT (emptied first): the logs, the trajectories,
# ref.calibration.yaml, calibration.json (with the truth), sonar-map.yaml/.bt (the navigation
# map the fleet gets: the laser's walls and free space, table tops and glass from the sonar,
# docs/rig-map.md), raw-sonar-map.yaml (the sonar alone), laser-map.yaml, map.json, and one
# NAME.log per step.
set -euo pipefail
[ $# = 4 ] || { echo "usage: rig_pipeline.sh BIN OUT WORLD SEED" >&2; exit 2; }
bin="$1" rig="$2" world="$3" seed="$4"
log() { echo "[sonarfleet] $*" >&2; }
rm -rf "$rig"
mkdir -p "$rig"
"$bin/rig-sim" --out "$rig" --world "$world" --seed "$seed" >"$rig/rig-sim.json" 2>"$rig/rig-sim.log" ||
  { cat "$rig/rig-sim.log" >&2; exit 1; }
tail -n 2 "$rig/rig-sim.log" >&2
run_rig() {  # run_rig NAME CMD...: one rig step, its output kept in $rig/NAME.log
  local name="$1"; shift
  if ! "$@" >"$rig/$name.log" 2>&1; then
    cat "$rig/$name.log" >&2; echo "rig_pipeline: the rig step '$name' failed" >&2; exit 1
  fi
}
log "    laser SLAM over the calibration drive, then the calibration (wheels, 8 sonar mounts)"
run_rig slam-calibration "$bin/calibration-rig" slam --rig --log "$rig/calibration.lcmlog" --robot ref \
  --start "$(cat "$rig/calibration-start.txt")" --trajectory "$rig/calibration-trajectory.txt"
run_rig calibrate "$bin/calibration-rig" calibrate --log "$rig/calibration.lcmlog" --robot ref \
  --trajectory "$rig/calibration-trajectory.txt" --out "$rig/ref.calibration.yaml" --report "$rig/calibration.json" \
  --world calibration-eval
log "    laser SLAM over the survey with the calibrated wheels, then the sonar map with the calibrated mounts"
run_rig slam-survey "$bin/calibration-rig" slam --rig --log "$rig/survey.lcmlog" --robot ref \
  --calibration "$rig/ref.calibration.yaml" --start "$(cat "$rig/survey-start.txt")" --trajectory "$rig/survey-trajectory.txt"
run_rig map "$bin/calibration-rig" map --log "$rig/survey.lcmlog" --robot ref --trajectory "$rig/survey-trajectory.txt" \
  --calibration "$rig/ref.calibration.yaml" --out "$rig/sonar-map.yaml" --sonar-out "$rig/raw-sonar-map.yaml" \
  --laser-out "$rig/laser-map.yaml" \
  --octomap "$rig/sonar-map.bt" --report "$rig/map.json"

