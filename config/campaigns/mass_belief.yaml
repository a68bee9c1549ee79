# Model mismatch (issue 19, docs/estimation.md "Model mismatch"): the default
# mission with the box heavier or lighter than the mission says. The
# controller believes the mission's 3 kg (belief.boxes.box.mass_kg, the
# `belief:` section of docs/missions.md); the world's box weighs 3 kg x (1 +
# error), error -30 % .. +30 % in steps of 10 %: 2.1 .. 3.9 kg. The
# baseline's MPC and pose know nothing of the object, so its column is the
# payload alone; locomanip plans its force for the believed 3 kg.
#   build/locoman campaign config/campaigns/mass_belief.yaml --out out/mass_belief --engine local -j 2
# E2 at 8 kg under the same errors: config/campaigns/mass_belief_e2.yaml.
name: mass_belief
description: the default mission, the controller believes 3 kg, the box weighs 3 kg x (1 + error)
mission: config/missions/default.yaml
controllers: [locomanip, baseline]
set: [belief.boxes.box.mass_kg=3.0]
axes:
  - name: world_mass_kg
    path: world.boxes.0.mass_kg
    values: [2.1, 2.4, 2.7, 3.0, 3.3, 3.6, 3.9]
