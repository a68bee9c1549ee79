# Default arm bench trajectory (locoman arm). Angles in the motor's frame,
# relative to the zero set at the start (the bench arm hangs straight down
# when zeroed; q < 0 lifts it forward, q = -1.5708 would be horizontal).
# Minimum-jerk segments between waypoints: zero speed at every waypoint.
gains:
  kp_nm_per_rad: 200.0    # 1.2 kg link at 0.35 m, 2 N m gravity torque -> 0.01 rad static error
  kd_nms_per_rad: 3.0
zero_first: true          # exit, set zero, wait the silent period, enter
settle_s: 0.5             # hold at zero before t = 0
hold_s: 1.0               # hold the last angle before disabling
waypoints:                # [time_s, q_rad]
  - [0.0, 0.0]
  - [2.0, -1.0]           # lift forward (about 33 deg below horizontal)
  - [3.0, -1.0]
  - [4.5, -0.3]
  - [5.5, -1.2]
  - [7.0, -0.5]
  - [8.0, 0.0]            # back down
