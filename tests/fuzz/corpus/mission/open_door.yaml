# Open a heavy, resistant door: walk up to it, turn the handle (the door
# unlatches past the handle's latch angle), push the door to 60 degrees.
# Format: docs/missions.md. The world is config/world/door.yaml (door 1 m
# ahead, opening away from the robot; handle 0.80 m from the hinge, 0.55 m
# above the floor, reachable by the gripper from a 0.38 m stand).
name: open_door
description: turn the handle and push the door to 60 degrees

configs:
  robot: config/robot/aliengo.yaml
  locomotion: config/controller/locomotion.yaml
  mpc: config/controller/mpc.yaml
  stand: config/controller/stand.yaml
  arm_driver: config/arm/driver.yaml
  motor_dir: config/arm/motors

phase_defaults: config/missions/phase_defaults.yaml

world: config/world/door.yaml

phases:
  - type: stand
    height_m: 0.38
  - type: approach
    # The handle pivot is at y = 0.45 - 0.80 = -0.35 m, z = 0.01 + 0.54 = 0.55 m,
    # x = 1.0 - 0.02 - 0.05 = 0.93 m (door face minus standoff). From a 0.38 m
    # stand the gripper gets there with q = -asin(0.14 / 0.35) = -0.41 rad,
    # 0.30 + 0.35 cos(0.41) = 0.62 m ahead of the trunk centre.
    pose: {position_xy_m: [0.31, -0.35], yaw_rad: 0.0}
    speed_mps: 0.3
  - type: open_door
    door: door
    target_angle_rad: 1.0472        # 60 degrees
    timeout_s: 30.0
  - type: stand
    height_m: 0.38
