# The mission controller (include/locoman/runtime/mission_controller.hpp):
# the planning pipeline's schedule, the arm's gains while manipulating, the
# safe stop.
planning:
  period_ticks: 33          # a planning cycle (planner -> pose) every 33 ticks: about 30 Hz (paper)
  latency_ticks: 33         # its result is applied this many ticks after its start (fixed: replay-exact)
  blend_ticks: 33           # a new plan takes over from the one in use linearly over this many ticks (no reference steps)
  hooks_per_slice: 1        # Ipopt hook points (of the kinds below) per tick: the work of one slice
  # Which hook points end a slice. Not the iteration end: it comes right
  # before the next Hessian, so a slice runs from a Hessian evaluation through
  # the KKT factorisation to the trial point, or from the trial point through
  # the line search to the next Hessian: the heaviest stretch Ipopt has with
  # no callback inside is split in two (worst tick 0.7-0.95 -> 0.4-0.6 ms,
  # docs/performance.md "Missions").
  yield_at:
    iteration_end: false
    hessian: true
    trial_point: true
    between_solves: true    # per-knot mode: one knot's NLP solved, the next not started
arm:
  kp_nm_per_rad: 80.0       # joint tracking of the pose optimisation's q_arm
  kd_nms_per_rad: 2.5
  damped_hold_kd_nms_per_rad: 3.0   # safe stop: damping only, no stiffness
  stow_q_rad: 0.0           # without an object the arm goes to this angle (0: forward) and holds it
  stow_speed_radps: 1.0     # mean rate of that motion (minimum-jerk): a hanging arm comes up in about 1.6 s
  # The object planner's vertical force on a held object is bounded by what the
  # arm can hold: this fraction of the actuator's torque limit (robot file), less
  # the link's weight, over the horizontal lever hinge -> object CoM (at least
  # the minimum). 10 kg at 0.42 m needs 41 N m of the 48: the planner then
  # plans no faster lift than the arm can make, and the MPC gets a force the arm
  # delivers. 1.0, not less: at 0.9 the bound (98 N) fell below 10 kg's weight
  # at the E3 arm angle and the plan let the box sink although the arm holds it.
  capacity_fraction: 1.0
  capacity_min_lever_m: 0.05
reach:                      # grasp / reach: the gripper to the grasp point (the centre of a top face)
  clearance_m: 0.005        # aim this far above the height at which the link's tip rests on the face
  integral_gain_per_s: 1.0  # the target moves by the remaining gripper error at this rate (1/s)...
  correction_max_m: 0.03    # ...by at most this far
  # The feet stay planted while reaching: the pose optimisation's horizontal CoM
  # is kept within this of the feet's centre (the support bound narrowed, same
  # penalty), so a low grasp point is reached by height and pitch as the
  # weights decide (E4), not by sliding the trunk over the feet at no cost
  # (0.13 m asked, 0.01 m tracked by the MPC in stand). -1: off.
  com_shift_max_m: 0.02
carry:
  # Walking with a held object (locomanip, fixed_force): the footholds step
  # around the CoM of robot and object, a shift of m / (M + m) times the
  # object's lead over the robot's CoM (8 kg: about 0.17 m), at most this.
  foothold_shift_max_m: 0.2
safe_stop:
  sit_height_m: 0.22        # trunk height when standing is no longer possible
  abort_arm_disable_s: 0.5  # after a failure or an operator abort: damped arm hold this long, then the motor is disabled (after success: at the end of run.post_mission_hold_s)
run:
  # After the mission's end (its last phase succeeded, or its safe stop began)
  # the run goes on this long: standing still, a held payload compensated as in
  # the last phase, every tick judged against the last phase's abort limits
  # (a breach fails the run: fell_after_mission). 3 s: long enough for the
  # falls seen within 1-2 s of a mission's end (E1 baseline, E3 fixed force).
  post_mission_hold_s: 3.0
pose:
  com_height_ref_m: 0.0     # p_rz^ref of eq:nlp_cost; 0: the stand height plus the CoM offset
  # Static balance: the CoM of robot + held object (8 kg at the gripper moves it
  # about 0.19 m forward) kept this far inside the feet's rectangle, a range of
  # p_r x, y of every knot (-1: off, the paper's free x-y) penalised outside by
  # the weight (1 cm out costs as much as 1 cm of CoM height error at Q_p 1e4).
  support_margin_m: 0.06
  support_weight_per_m2: 1.0e4
