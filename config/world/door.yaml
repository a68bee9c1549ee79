# A heavy, resistant hinged door 1 m in front of the robot (robot at the origin,
# facing +x); it opens away from the robot (+x). Pushing it open takes 20-40 N
# perpendicular to the leaf at 0.72 m from the hinge (paper E5: a heavy,
# resistant door; docs/missions.md, open_door). Contact and solver as default.yaml.
contact:
  ground_friction: 0.8          # Coulomb mu of the ground (pair mu = min of both surfaces)
  robot_friction: 1.0           # feet, trunk, arm
  soft_erp: 0.2                 # contact error reduction per step
  soft_cfm: 1.0e-5              # contact softness; keeps four-foot stance well conditioned
  max_correcting_vel_mps: 0.5   # penetration is resolved no faster than this
  surface_layer_m: 0.001        # allowed resting penetration
  max_contacts_per_pair: 4      # box faces; a foot sphere gives one

solver:
  stepper: world_step           # world_step (exact LCP) | quick_step (iterative)
  quick_step_iterations: 50
  quick_step_sor_w: 1.3
  erp: 0.2
  cfm: 1.0e-9
  seed: 1                       # ODE generator seed (used by quick_step)

gripper:
  attach_max_distance_m: 0.05   # gripper point -> object surface for attach() to succeed

held_arm:                       # CAN-free arm fixture (HeldArmPlant)
  q_rad: 0.0
  kp_nm_per_rad: 60.0
  kd_nms_per_rad: 2.0

boxes: []

door:
  hinge_position_m: [1.0, 0.45, 0.0]  # on the hinge axis at floor level (left edge seen by the robot)
  hinge_axis: [0.0, 0.0, 1.0]
  closed_direction: [0.0, -1.0, 0.0]  # hinge -> free edge; opening swings toward hinge_axis x closed_direction = +x
  width_m: 0.9
  height_m: 2.0
  thickness_m: 0.04
  mass_kg: 25.0                       # a heavy door leaf
  bottom_clearance_m: 0.01
  open_limit_rad: 1.6
  damping_nms_per_rad: 15.0           # viscous hinge resistance (closer's hydraulic damping)
  spring_nm_per_rad: 12.0             # door closer: 12.6 N m at 60 degrees
  coulomb_friction_nm: 10.0           # dry hinge friction: about 14 N at the handle before the door moves
  friction: 0.6                       # surface mu of panel and frame
  start_latched: true
  frame:
    post_width_m: 0.08
    depth_m: 0.12
    gap_m: 0.01
    lintel_height_m: 0.08
  handle:
    position_on_door_m: [0.80, 0.54, 0.05]  # from hinge, above the door bottom, standoff toward the robot
    length_m: 0.12                    # the lever points toward the hinge
    mass_kg: 0.3
    spring_nm_per_rad: 1.5            # return spring stiffness from the rest stop
    spring_preload_nm: 0.3            # holds the lever (0.18 N m gravity torque) on its rest stop
    damping_nms_per_rad: 0.02
    limits_rad: [0.0, 0.6]            # rest stop, full turn (34 degrees)
    latch_angle_rad: 0.28             # the door is held shut until the handle is turned past this (16 degrees)
    relatch: true
    relatch_door_angle_rad: 0.02
