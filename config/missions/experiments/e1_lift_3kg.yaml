# E1 (paper, shared reference section 1): lift a 3 kg object from the ground
# to a set arm angle in 2 s, then hold it. The box stands within reach of the
# standing robot (grasp point 0.61 m ahead of the trunk centre, see
# default.yaml), so the run compares the lift alone. make experiments runs it
# with locomanip and baseline; docs/results.md.
name: e1_lift_3kg
description: lift 3 kg from the ground to a set arm angle in 2 s

configs:
  robot: config/robot/aliengo.yaml
  locomotion: config/controller/locomotion.yaml
  mpc: config/controller/mpc.yaml
  stand: config/controller/stand.yaml
  arm_driver: config/arm/driver.yaml
  motor_dir: config/arm/motors

phase_defaults: config/missions/phase_defaults.yaml

world:
  contact:
    ground_friction: 0.8
    robot_friction: 1.0
    soft_erp: 0.2
    soft_cfm: 1.0e-5
    max_correcting_vel_mps: 0.5
    surface_layer_m: 0.001
    max_contacts_per_pair: 4
  solver:
    stepper: world_step
    quick_step_iterations: 50
    quick_step_sor_w: 1.3
    erp: 0.2
    cfm: 1.0e-9
    seed: 1
  gripper:
    attach_max_distance_m: 0.05
  robot_start:
    position_xy_m: [0.0, 0.0]
    yaw_rad: 0.0
  boxes:
    - name: box
      mass_kg: 3.0
      size_m: [0.20, 0.20, 0.25]
      position_m: [0.61, 0.0, 0.125]   # on the ground, within reach of the standing robot
      rpy_rad: [0.0, 0.0, 0.0]
      friction: 0.7
      grasp_point_m: [0.0, 0.0, 0.125]  # top-face centre (the default, spelled out)


phases:
  - type: stand
    height_m: 0.38
  - type: grasp
    object: box
  - type: lift
    arm_angle_rad: -0.3
    lift_time_s: 2.0
  - type: wait
    duration_s: 2.0
