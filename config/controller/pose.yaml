# Pose optimisation (paper eq. nlp_cost - fm; docs/pose.md). Loaded strictly
# by loadPoseConfig (include/locoman/pose/pose_config.hpp).
pose:
  # baseline | squat | pitch | mixed (the weights below). The paper's lifts and
  # carries (E1, E2, E6) hold CoM height and pitch: baseline. Under a heavy load
  # the others trade pitch for arm torque (tau -> 0 with the arm vertical): with
  # 8 kg the mixed preset pitched nose-up while the gripper was below the hinge
  # and flipped to nose-down once it rose above it, which tipped the robot over
  # its front feet (an earlier build's 8 kg carry). E4 sets each preset.
  preset: baseline
  # Cost eq. (nlp_cost): Q_p (p_rz - p_rz_ref)^2 + ||Theta - Theta_ref||^2_QTheta + Q_tau tau^2,
  # with Q_p in 1/m^2, Q_Theta on [roll, pitch, yaw] in 1/rad^2, Q_tau in 1/(N m)^2.
  # A 1 cm height error costs Q_p * 1e-4, a 0.1 rad pitch Q_Theta * 1e-2, 1 N m of
  # arm torque Q_tau. The paper's presets (E4): baseline tracks height and pitch
  # and reaches with the arm; lower Q_p -> squat; lower Q_Theta -> pitch; balanced -> mixed.
  presets:
    baseline:
      com_height_weight: 1.0e5
      rpy_weights: [1000.0, 1000.0, 100.0]
      arm_torque_weight: 0.01
    squat:
      com_height_weight: 20.0
      rpy_weights: [1000.0, 1000.0, 100.0]
      arm_torque_weight: 0.01
    pitch:
      com_height_weight: 1.0e5
      rpy_weights: [1000.0, 1.0, 100.0]
      arm_torque_weight: 0.01
    mixed:
      com_height_weight: 400.0
      rpy_weights: [1000.0, 8.0, 100.0]
      arm_torque_weight: 0.01
  # eq. (pz): every hip's height above the ground (the feet stay on the ground;
  # thigh + calf are 0.5 m, so this band keeps each leg reachable).
  hip_height_band_m: [0.24, 0.44]
  # eq. (theta)
  roll_bounds_rad: [-0.35, 0.35]
  pitch_bounds_rad: [-0.4, 0.4]
  yaw_deviation_rad: 0.5        # |yaw - yaw_ref| bound
  # eq. (qarm): the robot file's arm joint limits, narrowed by this margin
  arm_joint_margin_rad: 0.05
  # Door-frame collision: each check point keeps a horizontal distance of
  # obstacle radius + clearance_m from each vertical obstacle (frame post):
  # (x - cx)^2 + (y - cy)^2 >= (r + clearance)^2, smooth in the pose.
  collision:
    clearance_m: 0.03
    body_points_m:              # body frame about the trunk centre: trunk corners, thigh joints
      - [0.3235, 0.075, 0.0]
      - [0.3235, -0.075, 0.0]
      - [-0.3235, 0.075, 0.0]
      - [-0.3235, -0.075, 0.0]
      - [0.2407, 0.138, 0.0]
      - [0.2407, -0.138, 0.0]
      - [-0.2407, 0.138, 0.0]
      - [-0.2407, -0.138, 0.0]
    arm_fractions: [0.5, 1.0]   # along the arm link from the hinge (1 = gripper point)
  solver:
    mode: stacked               # stacked (one NLP over all knots) | per_knot (docs/performance.md)
    # Ipopt's KKT solver: block_ldlt (locoman's, exploits the per-knot blocks;
    # pose/kkt_block_ldlt.hpp) | mumps (Ipopt's default; 3-5x slower here,
    # docs/performance.md "KKT solver"). Both give the same poses within tolerance.
    linear_solver: block_ldlt
    max_iterations: 25          # Ipopt max_iter, never max_cpu_time: at most 27 slices (docs/pose.md)
    tolerance: 1.0e-8
    constraint_tolerance: 1.0e-8
    acceptable_tolerance: 1.0e-6
    warm_start: true            # primal and dual variables from the previous cycle
    warm_mu_init: 1.0e-4
    warm_bound_push: 1.0e-6
    accept_violation_max: 1.0e-6  # own check of the returned point [m, rad, N]
