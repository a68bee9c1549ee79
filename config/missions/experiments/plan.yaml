# The paper's experiments E1-E6 (shared reference section 1) as runs of
# `locoman run`: mission file, controllers, sweep points (`--set` overrides).
# Read by tests/experiments/run_experiments.py (make experiments), which
# writes docs/results.md. `pass:` holds each verdict's numbers; `expected:`
# the verdict this build reaches (reproduced | not_reproduced), checked by the
# claim test of `make test` (run_experiments.py --quick --check) for E1, E2
# (its quick point, both controllers), E3 (0.25 s, both variants) and E5.
experiments:
  - id: E1
    expected: not_reproduced
    finding: "Half of the claim holds: the pitch error is 0.42 of the baseline's, the CoM height error only 0.64. The loco-manipulation run's errors are measured against its own pose-optimisation references, which change every planning cycle (33 ticks, published at a fixed latency) without interpolation between consecutive plans; the height error peaks at those steps. Next: blend consecutive plans."
    title: lift 3 kg from the ground to a set arm angle in 2 s
    claim: the loco-manipulation MPC holds CoM height and pitch while the baseline MPC does not
    criterion: locomanip's max CoM height error and max pitch error are each at most half the baseline's, and locomanip succeeds
    mission: config/missions/experiments/e1_lift_3kg.yaml
    controllers: [locomanip, baseline]
    pass: {max_ratio: 0.5}
  - id: E2
    expected: not_reproduced
    finding: "Lifts of 4 kg and more end in a fall during the lift: the trunk pitches nose-down past the abort limit while the arm saturates (feed-forward plus PD reach the 48 N m limit) and the object swings; the object planner's lower force bound (0 N) then lets it drop. Not yet diagnosed to the end: suspected the arm's fixed-joint grasp offset and the pose optimisation's gripper target when the trunk is pitched."
    title: payload sweep 1-10 kg, lifted and carried
    claim: the baseline MPC fails with objects heavier than 5 kg; the proposed controller lifts and carries 8 kg
    criterion: locomanip succeeds at 8 kg, and the baseline fails at some payload where locomanip succeeds (the sweep shows where each stops)
    mission: config/missions/experiments/e2_lift_carry.yaml
    controllers: [locomanip, baseline]
    sweep:
      - {label: 1kg, set: [world.boxes.0.mass_kg=1]}
      - {label: 2kg, set: [world.boxes.0.mass_kg=2]}
      - {label: 3kg, set: [world.boxes.0.mass_kg=3]}
      - {label: 4kg, set: [world.boxes.0.mass_kg=4]}
      - {label: 5kg, set: [world.boxes.0.mass_kg=5]}
      - {label: 6kg, set: [world.boxes.0.mass_kg=6]}
      - {label: 7kg, set: [world.boxes.0.mass_kg=7]}
      - {label: 8kg, set: [world.boxes.0.mass_kg=8]}
      - {label: 9kg, set: [world.boxes.0.mass_kg=9]}
      - {label: 10kg, set: [world.boxes.0.mass_kg=10]}
    quick_points: [8kg]
    pass: {locomanip_must_carry: 8kg}
  - id: E3
    expected: not_reproduced
    finding: "Both variants finish the 0.25 s lift of 10 kg but with pitch errors of 0.45-0.56 rad, the planner variant not better than the fixed force: the heavy-load problem of E2 dominates."
    title: dynamic lift of 10 kg in 2 s, 0.5 s and 0.25 s
    claim: with a fixed quasi-static manipulation force the robot degrades at 0.5 s and fails at 0.25 s; with the object planner it keeps balance
    criterion: with the planner the 0.25 s lift succeeds; the fixed-force variant fails there or shows at least twice the planner's max pitch error
    mission: config/missions/experiments/e3_dynamic_lift_10kg.yaml
    controllers: [locomanip, fixed_force]
    sweep:
      - {label: 2s, set: [phases.2.lift_time_s=2.0]}
      - {label: 0.5s, set: [phases.2.lift_time_s=0.5]}
      - {label: 0.25s, set: [phases.2.lift_time_s=0.25]}
    quick_points: [0.25s]
    pass: {fast_point: 0.25s, min_pitch_ratio: 2.0}
  - id: E4
    expected: not_reproduced
    finding: "The reach to the low box's grasp point (0.06 m above the ground) times out in the grasp phase for every preset: the arm and trunk do not bring the gripper within the 3 cm reach tolerance (not yet diagnosed: the hip-height band of the pose optimisation may keep the trunk too high). The presets' pose order itself is shown by tests/unit/pose_optimizer_test.cpp (CoM squat 0.273 < mixed 0.327 < pitch 0.338 m)."
    title: low-object pick with the four pose-weight presets
    claim: the weights give a baseline, a squatted, a pitched and a mixed pose; all complete the lift
    criterion: all four presets lift; the squat preset's lowest CoM reference is below the baseline's and the pitch preset's largest pitch reference above the baseline's
    mission: config/missions/experiments/e4_low_pick.yaml
    controllers: [locomanip]
    sweep:
      - {label: baseline, set: [pose.pose.preset=baseline]}
      - {label: squat, set: [pose.pose.preset=squat]}
      - {label: pitch, set: [pose.pose.preset=pitch]}
      - {label: mixed, set: [pose.pose.preset=mixed]}
    pass: {}
  - id: E5
    expected: reproduced
    finding: "Reproduced with locomanip: the gripper closes on the lever, the trunk rolls to -0.30 rad to turn the handle past its latch (the pose optimisation's roll follows the planned handle angle), the door is cracked through the held handle, let go and pushed along its arc with the planned force perpendicular to it (mean 19 N, peak 63 N on this 25 kg door with a 12 N m/rad closer and 10 N m hinge friction) to 1.074 rad (61.5 deg) at most, zero frame-contact ticks, done after 16.2 s. The baseline MPC (same references, no f_m in its MPC) turns and cracks the door too, but while pushing the door's reaction turns its trunk (yaw down to -0.18 rad), the gripper falls short of the push point's arc and the door stalls at 1.022 rad (58.5 deg) until the phase times out. fixed_force reaches 1.074 rad."
    title: open a heavy, resistant hinged door
    claim: turn the handle by body roll, then push the door open, collision-free with the frame
    criterion: door at 60 degrees or more, zero ticks of robot-frame contact
    mission: config/missions/open_door.yaml
    controllers: [locomanip, baseline]
    pass: {min_angle_deg: 60}
  - id: E6
    expected: not_reproduced
    finding: "Fails like E2 (falls during the 8 kg lift) before the carry starts."
    title: carry 8 kg while walking
    claim: the robot carries the 8 kg payload while walking
    criterion: locomanip lifts the 8 kg box and carries it at least 3 m
    mission: config/missions/experiments/e6_carry_8kg.yaml
    controllers: [locomanip]
    pass: {min_distance_m: 3.0}
