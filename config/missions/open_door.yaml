# Open a heavy, resistant door (paper E5): walk up to it, grasp the handle,
# turn it by rolling the trunk (the door unlatches past the handle's latch
# angle), crack the door open through the handle, let go, push the door past
# 60 degrees with the force perpendicular to the door, stand.
# Format: docs/missions.md. The world is config/world/door.yaml (door 1 m
# ahead, opening away from the robot; handle 0.80 m from the hinge, 0.55 m
# above the floor, reachable by the gripper from a 0.38 m stand). The door
# sub-phases' parameters are the open_door defaults of phase_defaults.yaml.
name: open_door
description: turn the handle and push the door to 60 degrees

configs:
  robot: config/robot/aliengo.yaml
  locomotion: config/controller/locomotion.yaml
  mpc: config/controller/mpc_door.yaml   # stiffer horizontal tracking of the pose plan
  stand: config/controller/stand.yaml
  arm_driver: config/arm/driver.yaml
  motor_dir: config/arm/motors

phase_defaults: config/missions/phase_defaults.yaml

world: config/world/door.yaml

phases:
  - type: stand
    height_m: 0.38
  - type: approach
    # Stop where the trunk sits between the pose that grasps the lever and the
    # poses that turn the handle (the trunk rolls about the lever's axis) and
    # crack the door (it yaws with the door), so the pose optimisation's trunk
    # offsets stay inside the standing body-offset limit (locomotion.yaml
    # goal.max_body_offset_m). The lever grasp point (pivot 0.80 m from the
    # hinge, grasped 0.06 m toward its tip) is at y = 0.45 - 0.74 = -0.29 m,
    # z = 0.55 m, x = 1.0 - 0.02 - 0.05 - 0.045 = 0.885 m.
    pose: {position_xy_m: [0.30, -0.33], yaw_rad: 0.0}
    speed_mps: 0.3
  - type: open_door
    door: door
    # Past 60 degrees (1.0472 rad) with the tolerance: success at >= 1.07 rad.
    target_angle_rad: 1.10
    angle_tolerance_rad: 0.03
    handle_angle_rad: 0.33          # turned 0.05 rad past the latch (0.28)
    timeout_s: 30.0
  - type: stand
    height_m: 0.38
