# State estimator: the first stage of the controller's step (docs/estimation.md:
# the two filters, the figures that made invariant_ekf the default).
# Trunk attitude, angular rate, position and velocity from the IMU and the leg
# kinematics of the stance feet; contact from the gait schedule and the foot
# force readings. Noise densities are per sqrt(Hz) (white noise) or per
# sqrt(s) (random walks); sigmas of measurements are per reading.
filter: invariant_ekf          # invariant_ekf | linear_kf

contact:
  use_foot_force: true         # false: the gait schedule alone
  force_on_n: 30.0             # hysteresis on the foot force reading: touch above ...
  force_off_n: 15.0            # ... lift below
  require_schedule: true       # a foot counts only while the schedule has it in stance
  phase_trust_window: 0.2      # trust ramps up / down over this fraction of stance at both ends
  min_trust: 0.1               # trust at the very ends of a stance

legs:
  ground_height_m: 0.0         # flat ground under the stance feet (the foot sphere's radius is added)
  lying_height_m: 0.1          # lowest trunk-centre height at reset (trunk resting on the ground)
  untrusted_noise_factor: 100.0  # noise x (1 + (1 - trust) x this) for a leg of low trust

linear_kf:                     # Cheetah-Software's LinearKFPositionVelocityEstimator
  position_process_sigma_m: 0.0316  # Cheetah-Software: Q = dt / 20 x 0.02
  accel_sigma_mps2: 0.099        # dt x 9.8 / 20 x 0.02
  foot_process_sigma_m: 0.0447     # dt x 0.002
  leg_position_sigma_m: 0.0316     # R = 0.001
  leg_velocity_sigma_mps: 0.316    # R = 0.1
  foot_height_sigma_m: 0.0316      # R = 0.001
  initial_position_sigma_m: 0.01
  initial_velocity_sigma_mps: 0.1

invariant_ekf:                 # contact-aided invariant EKF (Hartley et al., IJRR 2020)
  gyro_noise_radps: 0.01
  accel_noise_mps2: 0.1
  gyro_bias_walk_radps: 0.0001
  accel_bias_walk_mps2: 0.001
  contact_velocity_sigma_mps: 0.01
  kinematics_sigma_m: 0.005
  encoder_sigma_rad: 0.002
  foot_height_measurement: true
  foot_height_sigma_m: 0.01
  initial_attitude_sigma_rad: 0.02
  initial_yaw_sigma_rad: 0.001
  initial_velocity_sigma_mps: 0.1
  initial_position_sigma_m: 0.01
  initial_gyro_bias_sigma_radps: 0.01
  initial_accel_bias_sigma_mps2: 0.1

health:
  gate_chi2: 16.27             # Mahalanobis gate of one leg's 3-D measurement (chi^2, 3 dof, p = 0.001)
  foot_velocity_sigma_mps: 0.1 # a stance foot's measured ground velocity scatters this much (the slip test)
  max_rejected_ticks: 200      # every contact leg rejected this long: diverged (valid = false)
  max_imu_invalid_ticks: 50    # IMU invalid or saturated this long: diverged
  gyro_saturation_radps: 34.9  # a component at or above: saturated (2000 deg/s)
  accel_saturation_mps2: 156.0 # (16 g)
  max_position_sigma_m: 0.5    # covariance bounds
  max_velocity_sigma_mps: 0.5
  max_attitude_sigma_rad: 0.2
  max_dt_s: 0.02               # a longer step is clamped
