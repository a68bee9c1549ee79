name: test
configs:
  robot: config/robot/aliengo.yaml
  locomotion: config/controller/locomotion.yaml
  mpc: config/controller/mpc.yaml
  stand: config/controller/stand.yaml
  arm_driver: config/arm/driver.yaml
  motor_dir: config/arm/motors
phase_defaults: config/missions/phase_defaults.yaml
world:
  contact: {ground_friction: 0.8, robot_friction: 1.0, soft_erp: 0.2, soft_cfm: 1.0e-5, max_correcting_vel_mps: 0.5, surface_layer_m: 0.001, max_contacts_per_pair: 4}
  solver: {stepper: world_step, quick_step_iterations: 50, quick_step_sor_w: 1.3, erp: 0.2, cfm: 1.0e-9, seed: 1}
  boxes:
    - {name: box, mass_kg: -3.0, size_m: [0.2, 0.2, 0.25], position_m: [1.5, 0.0, 0.125], rpy_rad: [0, 0, 0], friction: 0.7}
phases:
  - type: stand
