# sonarfleet world (format: maps/README.md); hand-written for `scripts/eval calib-sim`
# (calibration-rig/calib_eval_main.cc) and the calibrate command's end-to-end test.
# The calibration room with only the laser reference robot, whose TRUE wheel radii and
# baseline are 5 % off its nominal model and whose 8 sonars are all mounted off
# (up to 3 cm and 5 deg) - what the calibration has to find.
format_version: 1
name: calibration-eval
description: "calibration room, the reference robot alone with wheels, baseline and all 8 sonar mounts off nominal"
map: calibration.yaml
robots:
  - id: ref
    model: reference
    start: [1.2, 2.5, 0.0]
    true:
      wheel_radius_left_pct: 5.0
      wheel_radius_right_pct: -5.0
      baseline_pct: 5.0
      sonars:
        - {index: 0, dx_m: 0.020, dy_m: -0.015, dtheta_deg: 3.0}
        - {index: 1, dx_m: -0.010, dy_m: 0.025, dtheta_deg: -4.0}
        - {index: 2, dx_m: 0.015, dy_m: 0.010, dtheta_deg: 2.5}
        - {index: 3, dx_m: -0.025, dy_m: -0.010, dtheta_deg: -3.5}
        - {index: 4, dx_m: 0.010, dy_m: 0.020, dtheta_deg: 4.5}
        - {index: 5, dx_m: 0.030, dy_m: -0.020, dtheta_deg: -2.0}
        - {index: 6, dx_m: -0.015, dy_m: -0.025, dtheta_deg: 5.0}
        - {index: 7, dx_m: 0.005, dy_m: 0.015, dtheta_deg: -5.0}
