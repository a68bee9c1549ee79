# The paper's experiments E1-E6 (shared reference section 1) as runs of
# `locoman run`: mission file, controllers, sweep points (`--set` overrides,
# `value`: the swept quantity as a number). Read by
# tests/experiments/run_experiments.py (make experiments), which writes
# docs/results.md. `criterion:` is the paper's statement as a test, `pass:`
# its numbers; a verdict is reproduced (every part holds), partly reproduced
# (the report names the parts that do not) or not reproduced. `expected:` the
# verdict this build reaches (reproduced | partly_reproduced |
# not_reproduced), checked by the claim test of `make test`
# (run_experiments.py --quick --only E1,E2,E3,E5 --check: each experiment at
# its quick_points, every point when it has none). `finding:` why, in words:
# no figure from a run is typed here (the report prints the measured ones).
intro: >-
  Every run is judged over the whole run: the mission, then the post-mission hold
  (mission_controller.run.post_mission_hold_s, standing still with the payload
  compensated); a fall at any tick fails it (fell_after_mission) and every metric
  covers every tick. Where the simulator differs from the paper's setup: the
  paper's robot is a real Unitree Aliengo with a custom 1-DOF arm and its
  simulations ran in Simscape; here the robot model is the public Aliengo
  description with a 1-DOF arm whose actuator is limited to the robot file's
  arm.actuator.torque_limit_nm (48 N m; the paper does not state its arm's torque),
  simulated in ODE with the controllers of this repository.
experiments:
  - id: E1
    expected: reproduced
    finding: "The baseline's MPC knows nothing of the held box: it finishes the lift and the wait, then pitches past the abort limit in the post-mission hold (the paper: it 'struggles to maintain balance'). locomanip's MPC carries the planned manipulation force at the object's centre of mass."
    title: lift 3 kg from the ground to a set arm angle in 2 s
    claim: "the loco-manipulation MPC lifts the object and maintains the desired height and pitch throughout the entire task; the baseline MPC cannot follow the desired quantities and struggles to maintain balance"
    criterion: "over the whole run (the mission and its post-mission hold) locomanip succeeds and its max CoM height error and max pitch error are each at most half the baseline's; whether the baseline falls is reported"
    mission: config/missions/experiments/e1_lift_3kg.yaml
    controllers: [locomanip, baseline]
    pass: {max_ratio: 0.5}
  - id: E2
    expected: partly_reproduced
    finding: "From its boundary on the baseline falls during the carry, pitching forward: its MPC and pose optimisation know nothing of the object, so it neither leans back nor steps around the load's CoM. The paper's boundary is 'heavier than 5 kg'; how much of locomanip's payload comes from the additions beyond the paper is the ablation table at the end: without the foothold shift (and with the paper's components alone) locomanip no longer carries the paper's 8 kg."
    title: payload sweep 1-10 kg, lifted and carried
    claim: "with objects heavier than 5 kg the baseline MPC fails, while the proposed controller can still handle them, up to its maximum payload of 8 kg"
    criterion: "the baseline lifts and carries every payload up to 5 kg and fails at every payload above 5 kg; locomanip lifts and carries 8 kg and every lighter payload; both boundaries reported as measured, with the mass step"
    mission: config/missions/experiments/e2_lift_carry.yaml
    controllers: [locomanip, baseline]
    sweep_unit: kg
    ablation_column: locomanip's payload boundary
    sweep:
      - {label: 1kg, value: 1, set: [world.boxes.0.mass_kg=1]}
      - {label: 2kg, value: 2, set: [world.boxes.0.mass_kg=2]}
      - {label: 3kg, value: 3, set: [world.boxes.0.mass_kg=3]}
      - {label: 4kg, value: 4, set: [world.boxes.0.mass_kg=4]}
      - {label: 5kg, value: 5, set: [world.boxes.0.mass_kg=5]}
      - {label: 6kg, value: 6, set: [world.boxes.0.mass_kg=6]}
      - {label: 7kg, value: 7, set: [world.boxes.0.mass_kg=7]}
      - {label: 8kg, value: 8, set: [world.boxes.0.mass_kg=8]}
      - {label: 9kg, value: 9, set: [world.boxes.0.mass_kg=9]}
      - {label: 10kg, value: 10, set: [world.boxes.0.mass_kg=10]}
    quick_points: [5kg, 6kg, 8kg]
    pass: {baseline_max_kg: 5, locomanip_carries_kg: 8}
  - id: E3
    expected: partly_reproduced
    finding: "The fixed-force lifts at 0.5 s and 0.25 s finish the mission (lift, 2 s wait) and fall in the post-mission hold: the fast lift leaves the 10 kg box oscillating on the arm's PD (kp 80, kd 2.5 N m s/rad in mission_controller.yaml, underdamped with this load) until the robot pitches over; the arm's task does not change at the mission's end (the wait and the hold are the same carry). The replanned force of the object planner damps it. The set lift times of 0.5 s and 0.25 s are not what the arm does: it sits on its torque limit through both lifts (the measured lift durations and the time at the limit are in the verdict line), so the two fast lifts are nearly the same motion here; the paper does not state its arm's torque. The planner's vertical force is bounded by what the arm can hold (an addition beyond the paper; the ablations below switch it off in E2 and E6, not in this experiment)."
    title: dynamic lift of 10 kg in 2 s, 0.5 s and 0.25 s
    claim: "the 2 s lift is quasi-static and both variants succeed; at 0.5 s the controller with a fixed manipulation force cannot maintain the reference height and pitch; at 0.25 s it fails, while the approach with the object planner maintains balance and completes the task"
    criterion: "with the planner every lift time succeeds (the whole run); with the fixed force the 2 s lift succeeds, the 0.5 s lift completes (does not fail) with a max CoM height or pitch error at least twice the planner's (degrades), and the 0.25 s lift fails; the measured lift duration and the arm's time at its torque limit are reported"
    mission: config/missions/experiments/e3_dynamic_lift_10kg.yaml
    controllers: [locomanip, fixed_force]
    sweep:
      - {label: 2s, value: 2.0, set: [phases.2.lift_time_s=2.0]}
      - {label: 0.5s, value: 0.5, set: [phases.2.lift_time_s=0.5]}
      - {label: 0.25s, value: 0.25, set: [phases.2.lift_time_s=0.25]}
    pass: {quasi_static_point: 2s, degrade_point: 0.5s, fast_point: 0.25s, min_error_ratio: 2.0}
  - id: E4
    expected: partly_reproduced
    finding: "The low box's top face is out of the arm's reach at the stand height, so no preset reaches it with the arm alone: the baseline weights (Q_p 1e5 against Q_Theta, config/controller/pose.yaml) make pitch the cheaper trade and the baseline pose pitches, where the paper's baseline keeps height and pitch (its object is within the arm's reach). The reach keeps the pose's horizontal CoM near the planted feet's centre (an addition beyond the paper, mission_controller.yaml reach.com_shift_max_m; the ablations below switch it off in E2 and E6, not in this experiment), so each preset reaches by height and pitch as its weights decide, not by sliding the trunk over the feet. The margins are the least change counted as a different pose: above the trunk's tracking error while standing (E1)."
    title: low-object pick with the four pose-weight presets
    claim: "the baseline pose tracks CoM height and pitch and only uses the arm to reach; lower height weight gives a squatted pose, lower rotation weight a pitched pose, balanced weights a pose that uses all DOFs; all complete the lift"
    criterion: "all four presets complete the lift; during the reach (grasp phase) the baseline's references stay within 5 mm and 0.02 rad of the stand's; the squat's lowest CoM reference is more than 5 mm below the baseline's, the pitch preset's largest pitch reference more than 0.02 rad above the baseline's, and the mixed preset's both"
    mission: config/missions/experiments/e4_low_pick.yaml
    controllers: [locomanip]
    sweep:
      - {label: baseline, set: [pose.pose.preset=baseline]}
      - {label: squat, set: [pose.pose.preset=squat]}
      - {label: pitch, set: [pose.pose.preset=pitch]}
      - {label: mixed, set: [pose.pose.preset=mixed]}
    pass: {height_change_m: 0.005, pitch_change_rad: 0.02}
  - id: E5
    expected: partly_reproduced
    finding: "The door-frame posts are obstacles of the pose optimisation (the paper's collision constraint), which shapes the plan; the trunk follows the plan with its tracking error, which the door's reaction makes (backwards and towards the free-edge post). Diagnosed from the frame-contact ticks: the trunk's right side and the rear right foot touched the free-edge post late in the push, the trunk centimetres to the right of its planned path and yawed ahead of the planned yaw. locomanip's push now feeds the estimated trunk's error from the planned trunk back into its walking goal, (docs/planner.md, 'Collision-free in the motion'); with realistic sensors the shipped door's contacts also came from the crack, where the lever sagged under the latch angle, the door relatched and slammed against the rigid grasp and the estimator drifted (fixed: the crack plans the lever at the turn's target). At the harder doors (1.5x, 2.0x: hinge damping, closer spring and dry friction scaled together) the door's reaction still yaws the trunk past its plan and its rear touches the free-edge post: not reached (tried: yaw-error feedback and a larger clearance, both worse). The baseline MPC (same references, no f_m in its MPC) turns and cracks the door too, but while pushing, the door's reaction turns its trunk, the gripper falls short of the push point's arc and the door stalls below 60 degrees until the phase times out. The 60 degrees are the mission's target (the paper says 'push the door open')."
    title: open a heavy, resistant hinged door
    claim: "turn the handle by body roll, then push the door open, with collision-free trajectories with the door frame"
    criterion: "at the shipped door (1.0x) locomanip's run succeeds with the door past 60 degrees; locomanip has zero ticks of robot-frame contact at 1.0x, 1.5x and 2.0x the shipped door resistance; the baseline and the fixed force, and locomanip's success at the harder doors, are reported as measured"
    mission: config/missions/open_door.yaml
    controllers: [locomanip, baseline, fixed_force]
    sweep:
      - {label: 1.0x, value: 1.0, set: []}   # the shipped door, config/world/door.yaml: 15 N m s/rad, 12 N m/rad, 10 N m
      - {label: 1.5x, value: 1.5, set: [world.door.damping_nms_per_rad=22.5, world.door.spring_nm_per_rad=18, world.door.coulomb_friction_nm=15]}
      - {label: 2.0x, value: 2.0, set: [world.door.damping_nms_per_rad=30, world.door.spring_nm_per_rad=24, world.door.coulomb_friction_nm=20]}
    quick_points: [1.0x, 1.5x]   # 1.5x: the claim test judges a harder door's frame contacts too
    pass: {nominal_point: 1.0x, min_angle_deg: 60, collision_free_points: [1.0x, 1.5x, 2.0x]}
  - id: E6
    expected: reproduced
    finding: "With 8 kg ahead the CoM of robot and load sits well ahead of the trunk's and the front leg of each trot pair would carry most of both; the footholds step around that CoM (mission_controller.yaml carry.foothold_shift_max_m, an addition beyond the paper: see the ablations). Without it (ablations) the 8 kg carry falls. The paper gives no distance; the mission walks 3.5 m."
    title: carry 8 kg while walking
    claim: the robot carries the 8 kg payload while walking
    criterion: "locomanip lifts the 8 kg box and carries it at least 3 m while trotting, the whole run succeeding; the distance is reported"
    mission: config/missions/experiments/e6_carry_8kg.yaml
    controllers: [locomanip]
    ablation_column: locomanip
    pass: {min_distance_m: 3.0}
# Each addition beyond the paper, switched off by --set of its existing
# config key (the shipped values are the default run), in E2 (every sweep
# point) and E6 with locomanip; `paper_only` switches all of them off.
ablations:
  controller: locomanip
  experiments: [E2, E6]
  intro: >-
    What carries the results is not the paper's components alone. Each addition
    below is one config key of config/controller/mission_controller.yaml; the table
    after it re-runs E2 (every payload) and E6 with locomanip with one addition
    switched off, and with all of them off (paper_only: the paper's planner, pose
    optimisation and MPC alone).
  variants:
    - id: foothold_shift
      addition: "walking with a held object, the footholds step around the CoM of robot and object"
      why: "with a heavy load ahead the front leg of each trot pair carried most of robot and load"
      set: [mission_controller.carry.foothold_shift_max_m=0]
    - id: static_balance
      addition: "the pose optimisation keeps the CoM of robot and held object inside the feet's rectangle (a range on p_r x-y)"
      why: "free in x-y (the paper's pose optimisation) the pose slid the trunk towards the load"
      set: [mission_controller.pose.support_margin_m=-1]
    - id: reach_com_limit
      addition: "while reaching, the pose's horizontal CoM stays near the planted feet's centre"
      why: "with no force in the reach the free x-y let every E4 preset slide the trunk forward at no cost (identical poses)"
      set: [mission_controller.reach.com_shift_max_m=-1]
    - id: plan_blending
      addition: "consecutive plans are blended over a planning period"
      why: "without it the references step at every new plan (every 33 ticks)"
      set: [mission_controller.planning.blend_ticks=0]
    - id: arm_capacity
      addition: "the object planner's vertical force is bounded by what the arm can hold at the load's lever"
      why: "unbounded, the planner planned forces the arm could not give and the MPC balanced against a force that did not act"
      set: [mission_controller.arm.capacity_fraction=0]
    - id: paper_only
      set: [mission_controller.carry.foothold_shift_max_m=0, mission_controller.pose.support_margin_m=-1,
            mission_controller.reach.com_shift_max_m=-1, mission_controller.planning.blend_ticks=0,
            mission_controller.arm.capacity_fraction=0]
