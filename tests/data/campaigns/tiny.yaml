# A tiny campaign for the tests: 2 x 2 grid points, one controller: 4 short runs
# (the short stand timeout fails, the long one succeeds).
name: tiny
description: stand timeout x ground friction
mission: tests/data/campaigns/stand_short.yaml
controllers: [baseline]
set: [mission_controller.run.post_mission_hold_s=0.2]
axes:
  - name: stand_timeout_s
    path: phases.0.timeout_s
    values: [0.3, 4]
  - path: world.contact.ground_friction
    range: [0.6, 0.9]
    step: 0.3
seed:
  base: 7
  paths: [world.solver.seed]
