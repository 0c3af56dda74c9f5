# Laser reference robot: the sonar platform plus a laser. Robot model: the NOMINAL parameters the software believes (a world file may make the
# simulated truth differ). Format: config/robots/README.md.
format_version: 1
name: reference
radius_m: 0.17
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
  critical_angle_deg: 30        # fitted to the real UCI ring (docs/sonar-model-vs-real.md)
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
  mounts:
    - {index: 0, x_m: 0.150, y_m: 0.000, theta_deg: 0, group: 0}
    - {index: 1, x_m: 0.106, y_m: 0.106, theta_deg: 45, group: 1}
    - {index: 2, x_m: 0.000, y_m: 0.150, theta_deg: 90, group: 0}
    - {index: 3, x_m: -0.106, y_m: 0.106, theta_deg: 135, group: 1}
    - {index: 4, x_m: -0.150, y_m: 0.000, theta_deg: 180, group: 0}
    - {index: 5, x_m: -0.106, y_m: -0.106, theta_deg: -135, group: 1}
    - {index: 6, x_m: 0.000, y_m: -0.150, theta_deg: -90, group: 0}
    - {index: 7, x_m: 0.106, y_m: -0.106, theta_deg: -45, group: 1}
laser:                       # the only laser of the fleet, used once per deployment
  preset: urg-04lx           # or rplidar
  x_m: 0.05
  y_m: 0.0
  theta_deg: 0
