#!/usr/bin/env bash
# scripts/lib/localize_calibration_eval.sh BIN [localize-eval flags...] (scripts/eval
# localize-calibration): what calibration buys the sonar MCL, in process and seeded, without
# the fleet's other noise (global localization at the wrong place, traffic). Every robot has
# the rig robot's TRUE wheels (5 % off) and sonar mounts (localize-eval --true-like
# calibration-eval:ref); the same 20 runs per world (localize-track's: 30 m tracked, then a
# kidnapping) once with the filter on the nominal model and the driver's odometry, once on
# the true parameters with the odometry re-integrated from the ticks (--filter-truth: what
# fleet-agent does with a perfect calibration). ONE JSON object: {"nominal": {...}, "calibrated": {...}}.
set -euo pipefail
bin="$1"; shift
common=(--worlds classroom,office,willow --runs 20 --kidnap-after-m 30 --true-like calibration-eval:ref "$@")
nominal="$("$bin/localize-eval" "${common[@]}" | tail -n 1)"
calibrated="$("$bin/localize-eval" "${common[@]}" --filter-truth | tail -n 1)"
echo "{\"nominal\": $nominal, \"calibrated\": $calibrated}"
