#!/usr/bin/env bash
# The rig's offline chain end to end (docs/rig-map.md): scripts/lib/rig_pipeline.sh (rig-sim
# records the calibration and survey drives, calibration-rig slam / calibrate / slam / map
# turn them into the navigation map, as in scripts/demo), then map-score scores it against the world's sonar-view ground truth and
# localize-eval runs the same seeded sonar MCL runs on it and on the ground truth.
# tests/rig_map_eval.sh BIN [WORLD] [RUNS] [SEED]: the last line is ONE JSON object
# (scripts/eval rig-map): map_f1 / precision / recall / free agreement, tables closed, and
# the localize-eval figures on the rig's map (rig_*: world robot 0 on the nominal model), on
# the ground truth (truth_*), and on the rig's map as deployed (rig_calibrated_*: a robot the
# rig calibrated, its filter on that calibration; rig_uncalibrated_*: the same robot on the
# nominal model).
set -euo pipefail
bin="$1"; world="${2:-classroom}"; runs="${3:-30}"; seed="${4:-1}"
d="$(mktemp -d)/rig"
trap 'rm -rf "$(dirname "$d")"' EXIT
"$(dirname "$0")/../scripts/lib/rig_pipeline.sh" "$bin" "$d" "$world" "$seed"
score="$("$bin/map-score" --map "$d/sonar-map.yaml" --world "$world" --trajectory "$d/survey-trajectory.txt" | tail -n 1)"
rig="$("$bin/localize-eval" --worlds "$world" --runs "$runs" --map "$d/sonar-map.yaml" 2>/dev/null | tail -n 1)"
truth="$("$bin/localize-eval" --worlds "$world" --runs "$runs" 2>/dev/null | tail -n 1)"
# As deployed (scripts/demo): the robot is one the rig calibrated (the rig robot's true wheels
# and mounts, fleet-sim --true-like) and its filter runs on that calibration.
sed -e "s/^model: .*/model: default/" "$d/ref.calibration.yaml" >"$d/ref.default.calibration.yaml"
calibrated="$("$bin/localize-eval" --worlds "$world" --runs "$runs" --map "$d/sonar-map.yaml" \
  --true-like calibration-eval:ref --calibration "$d/ref.default.calibration.yaml" 2>/dev/null | tail -n 1)"
# The same robot on the nominal model: what the calibration buys.
uncalibrated="$("$bin/localize-eval" --worlds "$world" --runs "$runs" --map "$d/sonar-map.yaml" \
  --true-like calibration-eval:ref 2>/dev/null | tail -n 1)"
python3 - "$score" "$rig" "$truth" "$world" "$d/map.json" "$calibrated" "$uncalibrated" <<'PY'
import json, sys
score, rig, truth, world = json.loads(sys.argv[1]), json.loads(sys.argv[2])[sys.argv[4]], json.loads(sys.argv[3])[sys.argv[4]], sys.argv[4]
calibrated, uncalibrated = json.loads(sys.argv[6])[world], json.loads(sys.argv[7])[world]
report = json.load(open(sys.argv[5]))
keys = ["converged_rate", "rmse_m", "rmse_deg", "rmse_localized_m", "rmse_localized_deg",
        "false_localized_rate_before_kidnap", "kidnap_recovered_rate",
        "needless_lost_per_100m"]
out = {"world": world, "runs": rig["runs"], "passes": report["passes"], "tables": report["tables"],
       "map_f1": score["f1"], "map_precision": score["precision"], "map_recall": score["recall"],
       "map_free_agreement": score["free_agreement"]}
out.update({"rig_" + k: rig[k] for k in keys})
out.update({"truth_" + k: truth[k] for k in keys})
out.update({"rig_calibrated_" + k: calibrated[k] for k in keys})
out.update({"rig_uncalibrated_" + k: uncalibrated[k] for k in keys})
print(json.dumps(out))
PY
