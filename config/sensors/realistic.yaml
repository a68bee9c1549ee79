# Sensor profile "realistic": what an Aliengo-class robot's devices deliver
# (sim/sensors/sensor_model.hpp). SI units. The IMU figures are the Bosch
# Sensortec BMI088's datasheet values (BST-BMI088-DS001); the conversion to
# per-tick values at 1 kHz and which values are assumptions: docs/sensors.md.

latency_s: 0.001              # IMU, encoders, foot force: a reading of tick t arrives at t+1

imu:
  gyro:                       # rad/s
    noise_density: 2.443e-4   # 0.014 deg/s/sqrt(Hz) (datasheet): 7.7e-3 rad/s per sample at 1 kHz
    bias_random_walk: 9.7e-7  # rad/s^2/sqrt(Hz): the 2 deg/h bias stability reached after 100 s (assumed shape)
    initial_bias_sigma: 1.0e-3  # rad/s left after the start-up calibration (assumed; raw offset is +-1 deg/s)
    range: 34.907             # +-2000 deg/s range setting
  accel:                      # m/s^2, specific force
    noise_density: 1.716e-3   # 175 ug/sqrt(Hz) (datasheet): 0.054 m/s^2 per sample at 1 kHz
    bias_random_walk: 1.0e-4  # m/s^3/sqrt(Hz) (assumed: the datasheet gives no in-run stability)
    initial_bias_sigma: 0.02  # m/s^2 left after calibration (assumed; raw zero-g offset is +-20 mg)
    range: 117.68             # +-12 g range setting
  orientation_noise_rad: 1.0e-3   # the device's own attitude filter: white error per axis (assumed)
  yaw_drift_radps: 1.0e-4         # and its yaw drift without a magnetometer (assumed)

joints:
  counts_per_rev: 262144      # joint-side encoder resolution, 18 bits (assumed): 2.4e-5 rad per count
  velocity_noise_radps: 0.05  # differentiated encoder velocity (assumed)
  torque_noise_nm: 0.2        # torque estimated from the motor current (assumed)
  torque_scale: 1.0

foot_force:                   # one scalar per foot, N (assumed figures for the strain-gauge feet)
  noise_n: 5.0
  bias_n: 0.0
  bias_sigma_n: 5.0           # per-foot offset drawn at start
  scale: 1.0
  contact_threshold_n: 20.0   # the sensor's contact flag: reading above the foot's threshold
  contact_threshold_sigma_n: 5.0  # each foot's threshold differs from the nominal

perception:                   # boxes and the door, from a camera or motion capture on the trunk
  capture_rate_hz: 30.0
  latency_s: 0.05
  position_sigma_m: 0.005
  angle_sigma_rad: 0.02
  door_angle_sigma_rad: 0.01
  door_rate_sigma_radps: 0.05
  dropout_probability: 0.01   # per capture and object
  burst_probability: 0.002    # per capture: a burst of lost captures begins
  burst_s: 0.2
  fov_half_angle_rad: 1.4     # cone about the trunk's forward axis: nothing behind the robot
  range_m: 6.0
  occlude_held: true          # a box in the gripper is not seen

faults:                       # injected for tests (docs/faults.md); duration 0: off
  imu_dropout: {start_s: 0.0, duration_s: 0.0}
  perception_lost: {start_s: 0.0, duration_s: 0.0}
  perception_bias: {start_s: 0.0, duration_s: 0.0, position_m: [0.0, 0.0, 0.0]}
