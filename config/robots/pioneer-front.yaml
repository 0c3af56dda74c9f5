# Robot model for the real CARMEN logs (../shared/data/carmen-corrected, recorded on
# Pioneer-class robots): 8 sonars fanned over the FRONT half like a Pioneer's front array
# (+-10, +-30, +-50 deg; the outer pair at +-75 instead of +-90 so that their 15-deg cones
# stay inside the laser's 180 deg), so `carmen2lcm --virtual-sonar` derives every one of
# them from the front laser (a ring would leave 5 of 8 uncovered). The rest is the default
# robot. Format: config/robots/README.md.
format_version: 1
name: pioneer-front
radius_m: 0.25
slip_std_fraction: 0.02
kinematics:
  wheel_radius_left_m: 0.04
  wheel_radius_right_m: 0.04
  baseline_m: 0.30
  ticks_per_revolution: 1200
limits:
  max_v_mps: 0.5
  max_omega_radps: 2.0
  max_accel_mps2: 1.0
  max_alpha_radps2: 4.0
sonar:                       # 8 x HC-SR04 in a ring (seed 000's platform)
  half_angle_deg: 15
  critical_angle_deg: 89        # virtual sonar from a laser: an ideal cone, no specular dropouts
  min_range_m: 0.02
  max_range_m: 4.0
  range_noise_std_m: 0.003      # HC-SR04: a little noisier than the UCI ring's sonars
  range_noise_std_per_m: 0.004
  dropout_probability: 0.002
  dropout_probability_per_m: 0.007
  late_echo_probability: 0.25
  outlier_short_probability: 0.008
  outlier_long_probability: 0.008
  group_period_s: 0.025      # 2 groups of 4 at right angles: every sonar at 20 Hz
  crosstalk_probability: 0.0
  mounts:                    # on a 0.2 m circle
    - {index: 0, x_m: 0.052, y_m: 0.193, theta_deg: 75, group: 0}
    - {index: 1, x_m: 0.129, y_m: 0.153, theta_deg: 50, group: 1}
    - {index: 2, x_m: 0.173, y_m: 0.100, theta_deg: 30, group: 0}
    - {index: 3, x_m: 0.197, y_m: 0.035, theta_deg: 10, group: 1}
    - {index: 4, x_m: 0.197, y_m: -0.035, theta_deg: -10, group: 0}
    - {index: 5, x_m: 0.173, y_m: -0.100, theta_deg: -30, group: 1}
    - {index: 6, x_m: 0.129, y_m: -0.153, theta_deg: -50, group: 0}
    - {index: 7, x_m: 0.052, y_m: -0.193, theta_deg: -75, group: 1}
laser:                       # where the logs' laser is taken to be (carmen2lcm uses the log's offset)
  preset: urg-04lx
  x_m: 0.0
  y_m: 0.0
  theta_deg: 0
