# Sensor profile "ideal": the simulator's truth, as every run had it before
# the sensor models (kept for comparison). Every noise 0, no latency,
# perception at every tick without delay, everything in view.

latency_s: 0.0

imu:
  gyro: {noise_density: 0.0, bias_random_walk: 0.0, initial_bias_sigma: 0.0, range: 0.0}
  accel: {noise_density: 0.0, bias_random_walk: 0.0, initial_bias_sigma: 0.0, range: 0.0}
  orientation_noise_rad: 0.0
  yaw_drift_radps: 0.0

joints:
  counts_per_rev: 0           # no quantisation
  velocity_noise_radps: 0.0
  torque_noise_nm: 0.0
  torque_scale: 1.0

foot_force:
  noise_n: 0.0
  bias_n: 0.0
  bias_sigma_n: 0.0
  scale: 1.0
  contact_threshold_n: 0.0    # 0: the contact flag is the simulator's
  contact_threshold_sigma_n: 0.0

perception:
  capture_rate_hz: 1000.0     # every tick
  latency_s: 0.0
  position_sigma_m: 0.0
  angle_sigma_rad: 0.0
  door_angle_sigma_rad: 0.0
  door_rate_sigma_radps: 0.0
  dropout_probability: 0.0
  burst_probability: 0.0
  burst_s: 0.0
  fov_half_angle_rad: 3.141592653589793   # all around
  range_m: 1000.0
  occlude_held: false

faults:
  imu_dropout: {start_s: 0.0, duration_s: 0.0}
  perception_lost: {start_s: 0.0, duration_s: 0.0}
  perception_bias: {start_s: 0.0, duration_s: 0.0, position_m: [0.0, 0.0, 0.0]}
