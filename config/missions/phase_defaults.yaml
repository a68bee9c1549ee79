# Defaults of every mission phase (docs/missions.md). A mission's phase takes
# any of these keys to override them for that phase. Every key here is
# required: the code holds no limits, tolerances or times of its own.

safety:
  max_consecutive_solver_failures: 10   # MPC / planner solves failing in a row -> safe stop

abort:                          # fall detection, every phase (a phase's own abort: overrides)
  min_base_height_m: 0.20       # trunk centre above the ground (stands at 0.38)
  max_abs_roll_rad: 0.60
  max_abs_pitch_rad: 0.60

phases:
  stand:
    timeout_s: 8.0
    height_m: 0.38              # trunk centre above the ground
    height_tolerance_m: 0.03    # success: |z - height_m| within this ...
    settle_speed_mps: 0.10      # ... and |base velocity| below this ...
    settle_time_s: 0.3          # ... for this long
  approach:
    timeout_s: 30.0
    standoff_m: 0.61            # trunk centre -> grasp point, horizontal (arm mount 0.30 + reach 0.31)
    speed_mps: 0.3
    position_tolerance_m: 0.05
    yaw_tolerance_rad: 0.10
  grasp:
    timeout_s: 10.0
    reach_tolerance_m: 0.03     # gripper point -> grasp point to start closing
    close_time_s: 0.3           # the gripper closes at least this long
  lift:
    timeout_s: 8.0
    lift_time_s: 2.0
    height_tolerance_m: 0.03    # object rise >= height_m - this
    arm_angle_tolerance_rad: 0.05
  carry:
    timeout_s: 40.0
    speed_mps: 0.2
    position_tolerance_m: 0.08
    yaw_tolerance_rad: 0.15
  place:
    timeout_s: 8.0
    surface_height_m: 0.0       # the ground
    lower_time_s: 2.0
    height_tolerance_m: 0.02    # object centre within this above its resting height
  release:
    timeout_s: 3.0
    open_time_s: 0.3
  open_door:
    timeout_s: 30.0
    angle_tolerance_rad: 0.05
  walk:
    timeout_s: 120.0            # must exceed the phase's duration_s
  wait:
    timeout_s: 120.0            # must exceed the phase's duration_s
