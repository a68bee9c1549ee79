# tests/integration/post_mission_test.cpp: E1's lift (config/missions/experiments/e1_lift_3kg.yaml)
# with no wait after it, so the post-mission hold follows the lift itself.
name: lift_last_phase
description: E1 lift as the last phase (the hold follows it)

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
