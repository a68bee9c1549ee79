# T-Motor AK10-9 V1.1 (MIT mini-cheetah protocol). Ranges from the firmware
# (shared reference, section 3); they must match the motor's firmware exactly,
# or every packed value is scaled wrongly.
actuator:
  model: AK10-9
  can_id: 1
  master_id: 0
  torque_limit_nm: 48.0             # peak output torque (datasheet)
  position_range_rad: [-12.5, 12.5]
  velocity_range_radps: [-50.0, 50.0]
  torque_range_nm: [-65.0, 65.0]
  kp_range: [0.0, 500.0]
  kd_range: [0.0, 5.0]
firmware:
  reply_length: 8                   # id, p, v, t, temperature, error code
  watchdog_ms: 25                   # no command for 25 ms -> limp
  zero_silent_ms: 1000              # silent after set-zero
  zero_only_outside_motor_mode: true
physics:                            # for the simulated motor
  peak_torque_nm: 48.0
  rotor_inertia_kgm2: 0.0048        # reflected through the 9:1 gearbox
  viscous_friction_nms: 0.05
  ambient_c: 25.0
  # Rated 18 N m continuous reaches about 85 degC steady state: 60 / (18^2 * 300).
  heating_c_per_nm2s: 0.000617
  cooling_time_constant_s: 300.0
  over_temperature_c: 100.0
  bus_voltage_v: 24.0
