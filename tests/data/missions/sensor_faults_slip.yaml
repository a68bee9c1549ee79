# Walking over a low-friction patch (world `ground.patches`, docs/simulator.md):
# the feet slip in the patch; the sensor fault tests
# (tests/integration/sensor_faults_test.cpp) assert what the estimator and the
# robot do.
name: sensor_faults_slip
description: trot 1.5 m across a low-friction patch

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
  ground:
    patches:
      - {name: ice, x_min_m: 0.3, x_max_m: 1.3, y_min_m: -1.0, y_max_m: 1.0, friction: 0.05}
  solver:
    stepper: world_step
    quick_step_iterations: 50
    quick_step_sor_w: 1.3
    erp: 0.2
    cfm: 1.0e-9
    seed: 1

phases:
  - type: stand
    height_m: 0.38
  - type: walk
    velocity: [0.3, 0.0, 0.0]
    duration_s: 5.0
  - type: stand
    height_m: 0.38
