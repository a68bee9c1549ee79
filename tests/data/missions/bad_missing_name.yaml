configs:
  robot: config/robot/aliengo.yaml
  locomotion: config/controller/locomotion.yaml
  mpc: config/controller/mpc.yaml
  stand: config/controller/stand.yaml
  arm_driver: config/arm/driver.yaml
  motor_dir: config/arm/motors
phase_defaults: config/missions/phase_defaults.yaml
world: config/world/box_3kg.yaml
phases:
  - type: stand
