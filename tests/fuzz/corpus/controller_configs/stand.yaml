# Stand scenario: crouch -> stand up with a joint PD -> hold.
tick_rate_hz: 1000
crouch:
  joint_rad: [0.0, 1.25, -2.6]      # hip, thigh, calf (every leg; hips mirror by sign)
  settle_time_s: 0.5                # hold the crouch before standing up
stand:
  height_m: 0.38                    # trunk centre above the ground
  stance_width_extra_m: 0.0         # feet this much further out than the hips (y)
  stand_up_time_s: 1.5              # smooth (cosine) ramp from crouch to stand
  kp_nm_per_rad: [120.0, 120.0, 120.0]
  kd_nms_per_rad: [3.0, 3.0, 3.0]
  gravity_feedforward: true         # add -J^T (m g / 4) per leg once standing
arm:                                # held over CAN (ArmDriver -> MIT motor)
  q_rad: 0.0                        # link pointing forward
  kp_nm_per_rad: 40.0
  kd_nms_per_rad: 1.5
