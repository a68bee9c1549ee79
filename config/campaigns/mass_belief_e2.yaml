# Model mismatch on E2 (lift and carry, config/missions/experiments/e2_lift_carry.yaml)
# at 8 kg: the controller believes the mission's 8 kg (belief.boxes.box.mass_kg),
# the world's box weighs 8 kg x (1 + error), error -30 % .. +30 % in steps of
# 10 %: 5.6 .. 10.4 kg (docs/estimation.md, "Model mismatch").
#   build/locoman campaign config/campaigns/mass_belief_e2.yaml --out out/mass_belief_e2 --engine local -j 2
name: mass_belief_e2
description: E2 (lift and carry), the controller believes 8 kg, the box weighs 8 kg x (1 + error)
mission: config/missions/experiments/e2_lift_carry.yaml
controllers: [locomanip, baseline]
set: [belief.boxes.box.mass_kg=8.0]
axes:
  - name: world_mass_kg
    path: world.boxes.0.mass_kg
    values: [5.6, 6.4, 7.2, 8.0, 8.8, 9.6, 10.4]
