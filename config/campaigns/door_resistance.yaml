# The door (paper E5) as a map (docs/robustness.md): the door's resistance
# (hinge damping, closer spring and dry friction scaled together, 0.5x-2.0x
# of config/world/door.yaml's 15 N m s/rad, 12 N m/rad, 10 N m) x the push
# time (the open_door phase's push_time_s, 10 s by default): success and the
# robot-frame contacts (results.csv's door_frame_contact_ticks).
# 4 x 3 points x 1 controller = 12 runs.
name: door_resistance
description: open the door, resistance x push time, locomanip
mission: config/missions/open_door.yaml
controllers: [locomanip]
axes:
  - name: resistance
    sets:
      - {label: 0.50x, set: [world.door.damping_nms_per_rad=7.5, world.door.spring_nm_per_rad=6, world.door.coulomb_friction_nm=5]}
      - {label: 1.00x, set: []}
      - {label: 1.50x, set: [world.door.damping_nms_per_rad=22.5, world.door.spring_nm_per_rad=18, world.door.coulomb_friction_nm=15]}
      - {label: 2.00x, set: [world.door.damping_nms_per_rad=30, world.door.spring_nm_per_rad=24, world.door.coulomb_friction_nm=20]}
  - name: push_time_s
    path: phases.2.push_time_s
    values: [6, 10, 14]
