# The default mission under perturbation (docs/campaigns.md): where the box
# is, how heavy it is, how slippery the floor: random samples, the same ones
# for both controllers (paired runs). A quick look: -j 2 runs 2 at a time;
# on a cluster: --engine slurm. issue 21's 300-run campaign is this file with
# samples: 300 (and the sensor seeds once sensor profiles exist: add their
# seed path to seed.paths).
name: default_robustness
description: the default mission with the box moved, heavier or lighter, on a floor more or less slippery
mission: config/missions/default.yaml
controllers: [locomanip, baseline]
axes:
  - name: box_y_m
    path: world.boxes.0.position_m.1
    uniform: [-0.3, 0.3]
  - name: box_mass_kg
    path: world.boxes.0.mass_kg
    uniform: [1.0, 8.0]
  - name: ground_friction
    path: world.contact.ground_friction
    uniform: [0.5, 1.0]
samples: 20
seed:
  base: 21
  paths: [world.solver.seed]
