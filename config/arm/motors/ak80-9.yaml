# T-Motor AK80-9 V2 (MIT mini-cheetah protocol). Ranges from the firmware
# (shared reference, section 3).
actuator:
  model: AK80-9
  can_id: 1
  master_id: 0
  torque_limit_nm: 18.0             # peak output torque (datasheet)
  position_range_rad: [-12.5, 12.5]
  velocity_range_radps: [-25.64, 25.64]
  torque_range_nm: [-18.0, 18.0]
  kp_range: [0.0, 500.0]
  kd_range: [0.0, 5.0]
firmware:
  reply_length: 8
  watchdog_ms: 25
  zero_silent_ms: 1000
  zero_only_outside_motor_mode: true
physics:
  peak_torque_nm: 18.0
  rotor_inertia_kgm2: 0.0025
  viscous_friction_nms: 0.03
  ambient_c: 25.0
  # Rated 9 N m continuous reaches about 85 degC steady state: 60 / (9^2 * 300).
  heating_c_per_nm2s: 0.00247
  cooling_time_constant_s: 300.0
  over_temperature_c: 100.0
  bus_voltage_v: 24.0
