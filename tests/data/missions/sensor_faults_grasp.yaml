# The default mission's first half (stand, approach the 3 kg box, grasp it,
# lift it), the mission of the sensor fault tests
# (tests/integration/sensor_faults_test.cpp): perception lost or biased
# during the approach and the grasp (`--set sensors.faults.*`).
name: sensor_faults_grasp
description: approach, grasp and lift a 3 kg box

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
      position_m: [1.5, 0.0, 0.125]   # resting on the ground, 1.5 m ahead
      rpy_rad: [0.0, 0.0, 0.0]
      friction: 0.7
      grasp_point_m: [0.0, 0.0, 0.125]  # top-face centre (the default, spelled out)


phases:
  - type: stand
    height_m: 0.38
  - type: approach
    object: box
    standoff_m: 0.61
    speed_mps: 0.3
  - type: grasp
    object: box
  - type: lift
    height_m: 0.25
    lift_time_s: 1.5
