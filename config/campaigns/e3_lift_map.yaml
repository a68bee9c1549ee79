# E3 as a map (docs/campaigns.md): payload x lift time, the object planner
# (locomanip) against the fixed quasi-static force (fixed_force). A grid:
# 5 masses x 4 lift times x 2 controllers = 40 runs.
name: e3_lift_map
description: dynamic lift, payload mass x lift time, planner vs fixed force
mission: config/missions/experiments/e3_dynamic_lift_10kg.yaml
controllers: [locomanip, fixed_force]
axes:
  - name: mass_kg
    path: world.boxes.0.mass_kg
    range: [2, 10]
    step: 2
  - name: lift_time_s
    path: phases.2.lift_time_s
    values: [0.25, 0.5, 1.0, 2.0]
