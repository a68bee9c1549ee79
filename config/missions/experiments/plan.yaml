# The paper's experiments E1-E6 (shared reference section 1) as runs of
# `locoman run`: mission file, controllers, sweep points (`--set` overrides).
# Read by tests/experiments/run_experiments.py (make experiments), which
# writes docs/results.md. `pass:` holds each verdict's numbers; `expected:`
# the verdict this build reaches (reproduced | not_reproduced), checked by the
# claim test of `make test` (run_experiments.py --quick --check) for E1, E2
# (its quick point, both controllers), E3 (0.25 s, both variants) and E5.
experiments:
  - id: E1
    expected: reproduced
    finding: "Judged over the whole run (the mission, then the 3 s post-mission hold, mission_controller.run.post_mission_hold_s): locomanip holds height and pitch through both and succeeds; the baseline does not hold them and falls: it finishes the mission (lift, 2 s wait) and pitches past the 0.6 rad abort limit in the hold (when: the verdict line), which the earlier unjudged 1 s tail reported as a success; its MPC knows nothing of the held box. Both errors of locomanip are well under half the baseline's, also over the mission's ticks alone. What changed from the earlier 0.64 height ratio: consecutive plans are blended over a planning period (no reference step every 33 ticks), the arm follows the plan's gripper point by inverse kinematics from the measured trunk pose, the held object's force acts at its centre of mass (feed-forward and MPC), and the hold after the lift keeps the object where the set arm angle puts it (not where the lift's tolerance was first met)."
    title: lift 3 kg from the ground to a set arm angle in 2 s
    claim: the loco-manipulation MPC holds CoM height and pitch while the baseline MPC does not
    criterion: over the whole run (the mission and its post-mission hold) locomanip's max CoM height error and max pitch error are each at most half the baseline's, and locomanip succeeds (the whole run); whether the baseline falls is reported
    mission: config/missions/experiments/e1_lift_3kg.yaml
    controllers: [locomanip, baseline]
    pass: {max_ratio: 0.5}
  - id: E2
    expected: reproduced
    finding: "locomanip lifts and carries 1-8 kg (8 kg: max errors 0.018 m, 0.17 rad); 9 and 10 kg are lifted but fall within 0.8 s of the carry's start (roll, pitch), beyond the paper's 8 kg. Sensitive to the arm-capacity margin: with mission_controller.arm.capacity_fraction 0.9 instead of 1.0 the 9 and 10 kg carries also succeed, but the planner's bound then falls below 10 kg's weight at E3's hold pose and it lets the box sink back to the ground twice in 2 s although the arm can hold it, so 1.0 is kept. The baseline carries up to 4 kg over the whole run (its post-mission hold after the release included); 4 kg is its edge, decided by the plans' timing: it fell in the place phase (roll) with the pipeline's earlier schedule (a yield after every second Ipopt hook point of any kind) and finishes with the current one (a yield at each Hessian and trial point); from 5 kg it falls during the carry (pitch): its MPC and pose optimisation know nothing of the object, so it neither leans back nor steps around the load's CoM (the paper: the baseline fails above 5 kg; ours fails from 5 kg). The earlier 8 kg falls had controller causes, now fixed: the arm's joint target came from the planned trunk pose while the trunk lagged (object dragged; the baseline missed the lift height at 2 kg for the same reason, not for a physical one); the pose optimisation, free in x-y, slid the trunk towards the load (now a static-balance range on the CoM of robot and object); the mixed pose preset pitched the trunk nose-down 0.3 rad with 8 kg once the gripper rose above the hinge (default preset now baseline, which holds height and pitch as the paper's lifts do); and walking with 8 kg ahead overloaded the front leg of each trot pair (the footholds now step around the CoM of robot and load). 8 kg at the arm's full reach needs about 35 N m of its 48 N m."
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
    expected: reproduced
    finding: "Judged over the whole run (the mission, then the 3 s post-mission hold): with the planner all three lift times succeed; the fixed force succeeds at 2 s, and at 0.5 s and 0.25 s it finishes the mission (lift, 2 s wait) and then falls in the hold (pitch past the 0.6 rad abort limit, times in the verdict line): it fails at 0.25 s as the paper says, and at 0.5 s it already fails where the paper reports a degradation. Earlier reports counted only the mission's ticks and called both runs successes with about twice the planner's pitch error. The cause is not the arm going back to a plain hold after the mission (an earlier text said so): the arm's task does not change at the mission's end (the wait and the hold are the same carry), and runs with 2 s and 3 s waits are identical up to the fall; the fixed-force lift leaves the box oscillating on the underdamped arm (below) until the robot falls. The arm is at its limit here: 10 kg at the set arm angle needs 43 of the actuator's 48 N m, the arm saturates through the 0.25 s and 0.5 s lifts (both take about 0.5 s), and the planner's force is bounded by the arm's capacity (without the bound it planned 150 N the arm could not give and the robot fell). With the planner the box overshoots to 0.38 m, sags to 0.22 m and settles at 0.33 m; with the fixed force it oscillates between 0.15 and 0.44 m at about 1 Hz through the wait (the arm's PD, kp 80 / kd 2.5, is underdamped with 10 kg at 0.42 m; the replanned force damps it)."
    title: dynamic lift of 10 kg in 2 s, 0.5 s and 0.25 s
    claim: with a fixed quasi-static manipulation force the robot degrades at 0.5 s and fails at 0.25 s; with the object planner it keeps balance
    criterion: with the planner every lift time succeeds (the whole run, its post-mission hold included); the fixed force fails at 0.25 s, and at 0.5 s it fails or shows at least twice the planner's max pitch error (degrades)
    mission: config/missions/experiments/e3_dynamic_lift_10kg.yaml
    controllers: [locomanip, fixed_force]
    sweep:
      - {label: 2s, set: [phases.2.lift_time_s=2.0]}
      - {label: 0.5s, set: [phases.2.lift_time_s=0.5]}
      - {label: 0.25s, set: [phases.2.lift_time_s=0.25]}
    quick_points: [0.25s]
    pass: {fast_point: 0.25s, degrade_point: 0.5s, min_pitch_ratio: 2.0}
  - id: E4
    expected: reproduced
    finding: "All four presets reach the low box (top face 0.12 m above the ground, out of the arm's reach at the 0.38 m stand height) and lift it 0.19-0.20 m. During the reach the trunk reference (timeseries ref_height_m / ref_pitch_rad) differs as the paper describes: baseline 0.380 m and 0.12 rad nose down (Q_p 1e5 makes pitch the cheaper trade), squat 0.297 m and 0.00 rad, pitch 0.380 m and 0.23 rad, mixed 0.372 m and 0.18 rad (lowest trunk height, largest pitch reference) (tests/integration/low_pick_presets_test.cpp). The cause of the earlier timeouts: with no force in the reach the NLP's free x-y let every preset slide the trunk 0.13 m forward at no cost (identical poses), which the MPC in stand tracked by 0.01 m; the reach now keeps the pose's horizontal CoM within 2 cm of the planted feet's centre (mission_controller.yaml reach.com_shift_max_m). In the lift the torque term (3 kg held) reshapes the poses: squat rises from 0.26 m to the hip band's top, 0.44 m (max CoM height error 0.18 m), pitch goes 0.24 rad nose up (max pitch error 0.32 rad); both still finish."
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
    finding: "Reproduced with locomanip: the gripper closes on the lever, the trunk rolls to -0.30 rad to turn the handle past its latch (the pose optimisation's roll follows the planned handle angle), the door is cracked through the held handle, let go and pushed along its arc with the planned force perpendicular to it (mean 19 N, peak 63 N on this 25 kg door with a 12 N m/rad closer and 10 N m hinge friction) past 60 degrees (the angle in the verdict line: at most over the whole run, the post-mission hold included), zero frame-contact ticks, done after 16.2 s. The baseline MPC (same references, no f_m in its MPC) turns and cracks the door too, but while pushing the door's reaction turns its trunk (yaw down to -0.18 rad), the gripper falls short of the push point's arc and the door stalls at 1.022 rad (58.5 deg) until the phase times out. fixed_force reaches 1.074 rad."
    title: open a heavy, resistant hinged door
    claim: turn the handle by body roll, then push the door open, collision-free with the frame
    criterion: door at 60 degrees or more, zero ticks of robot-frame contact
    mission: config/missions/open_door.yaml
    controllers: [locomanip, baseline]
    pass: {min_angle_deg: 60}
  - id: E6
    expected: reproduced
    finding: "8 kg lifted and carried 3.58 m while trotting (max errors 0.018 m, 0.16 rad). It fell before: the front leg of each trot pair carried about 90 % of robot and load (the CoM of both sits 0.17 m ahead of the trunk's); the footholds now step around it (carry.foothold_shift_max_m)."
    title: carry 8 kg while walking
    claim: the robot carries the 8 kg payload while walking
    criterion: locomanip lifts the 8 kg box and carries it at least 3 m
    mission: config/missions/experiments/e6_carry_8kg.yaml
    controllers: [locomanip]
    pass: {min_distance_m: 3.0}
