# The campaign tests' mission: stand up and hold (about 1 s of simulated time,
# then a short post-mission hold, set by the campaigns). A stand phase with a
# timeout shorter than the stand-up fails (timeout), a longer one succeeds.
name: stand_short
configs:
  robot: config/robot/aliengo.yaml
  locomotion: config/controller/locomotion.yaml
  mpc: config/controller/mpc.yaml
  stand: config/controller/stand.yaml
  arm_driver: config/arm/driver.yaml
  motor_dir: config/arm/motors
phase_defaults: config/missions/phase_defaults.yaml
world: config/world/default.yaml
phases:
  - type: stand
    height_m: 0.38
