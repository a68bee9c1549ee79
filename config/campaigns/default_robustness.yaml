# The default mission under perturbation (docs/campaigns.md, docs/robustness.md):
# where the box is (+-0.3 m ahead and sideways), how heavy it is (1-8 kg), how
# slippery the floor (friction 0.5-1.0), with the realistic sensors (the
# mission's profile) and a fresh sensor noise and solver seed at every point:
# 300 random points, the same ones for both controllers (paired runs), 600
# runs. A quick look: --set nothing, just -j 2 and patience, or `samples: 20`
# in a copy; on a cluster: --engine slurm.
name: default_robustness
description: the default mission with the box moved, heavier or lighter, on a floor more or less slippery, realistic sensors
mission: config/missions/default.yaml
controllers: [locomanip, baseline]
axes:
  - name: box_x_m
    path: world.boxes.0.position_m.0
    uniform: [1.2, 1.8]
  - name: box_y_m
    path: world.boxes.0.position_m.1
    uniform: [-0.3, 0.3]
  - name: box_mass_kg
    path: world.boxes.0.mass_kg
    uniform: [1.0, 8.0]
  - name: ground_friction
    path: world.contact.ground_friction
    uniform: [0.5, 1.0]
samples: 300
seed:
  base: 21
  paths: [world.solver.seed, sensors.seed]
