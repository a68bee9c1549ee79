# The mission controller (include/locoman/runtime/mission_controller.hpp):
# the planning pipeline's schedule, the arm's gains while manipulating, the
# safe stop.
planning:
  period_ticks: 33          # a planning cycle (planner -> pose) every 33 ticks: about 30 Hz (paper)
  latency_ticks: 33         # its result is applied this many ticks after its start (fixed: replay-exact)
  hooks_per_slice: 2        # Ipopt hook points (iteration end, Hessian, trial point) per tick: the work of one slice
arm:
  kp_nm_per_rad: 80.0       # joint tracking of the pose optimisation's q_arm
  kd_nms_per_rad: 2.5
  damped_hold_kd_nms_per_rad: 3.0   # safe stop: damping only, no stiffness
  stow_q_rad: 0.0           # without an object the arm goes to this angle (0: forward) and holds it
  stow_speed_radps: 1.0     # mean rate of that motion (minimum-jerk): a hanging arm comes up in about 1.6 s
reach:                      # grasp / reach: the gripper to the grasp point (the centre of a top face)
  clearance_m: 0.005        # aim this far above the height at which the link's tip rests on the face
  integral_gain_per_s: 1.0  # the target moves by the remaining gripper error at this rate (1/s)...
  correction_max_m: 0.03    # ...by at most this far
safe_stop:
  sit_height_m: 0.22        # trunk height when standing is no longer possible
  abort_arm_disable_s: 0.5  # operator abort (Ctrl-C): damped arm hold this long, then the motor is disabled
pose:
  com_height_ref_m: 0.0     # p_rz^ref of eq:nlp_cost; 0: the stand height plus the CoM offset
