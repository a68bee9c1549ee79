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
    max_observation_age_s: 0.5  # the object's observation older than this: pause (approach to an object; docs/faults.md)
  grasp:
    timeout_s: 10.0
    max_observation_age_s: 0.5  # the object's observation older than this: pause (until it is held)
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
    max_observation_age_s: 0.5  # the door's observation older than this: pause (not while closing on / letting go of the lever)
    angle_tolerance_rad: 0.05   # push success: door angle >= target_angle_rad - this
    handle_tolerance_rad: 0.03  # turn success: handle angle >= handle_angle_rad - this
    reach_tolerance_m: 0.04     # gripper point -> lever grasp point (close) / push reach point (push)
    close_time_s: 0.3           # the gripper closes on the lever at least this long
    lever_grasp_along_m: 0.06   # grasp point: from the lever's pivot toward its tip (the middle of a 0.12 m lever)
    lever_grasp_standoff_m: 0.045   # ... and in front of the lever's axis: 3 cm clear of its 25 mm bar (attach: within 5 cm)
    turn_time_s: 2.0            # handle turn profile (minimum jerk)
    crack_angle_rad: 0.08       # door pushed open through the held handle (past the relatch angle) ...
    crack_time_s: 1.5           # ... over this long, then the gripper lets go
    release_time_s: 0.5         # the gripper opens at least this long
    push_distance_from_hinge_m: 0.72  # push point on the door surface, from the hinge axis ...
    push_height_m: 0.42         # ... and above the hinge base (below the handle lever)
    push_standoff_m: 0.04       # the gripper first reaches this far in front of the push point
    push_depth_m: 0.0           # pushing, the gripper target lies this far behind the surface (0: on it; > 0 presses, and the door then runs ahead of its profile)
    push_time_s: 10.0           # door opening profile (minimum jerk)
  walk:
    timeout_s: 120.0            # must exceed the phase's duration_s
  wait:
    timeout_s: 120.0            # must exceed the phase's duration_s
