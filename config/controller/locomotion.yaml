# Locomotion layer: gaits, swing legs, 1 kHz leg control and the walking
# controller's start-up. SI units. Leg order everywhere: FR, FL, RR, RL.
tick_s: 0.001

# A leg's phase runs over [0, 1) once per period; stance while phase < duty.
# Periods should be whole multiples of the MPC step (0.05 s) so the horizon
# samples every gait cycle the same way.
gaits:
  stand:
    period_s: 0.5
    duty_factor: 1.0
    phase_offsets: [0.0, 0.0, 0.0, 0.0]
  trot:                       # diagonal pairs FR+RL and FL+RR
    period_s: 0.4
    duty_factor: 0.5
    phase_offsets: [0.0, 0.5, 0.5, 0.0]
  walk:                       # one foot at a time: RL, FL, RR, FR
    period_s: 0.8
    duty_factor: 0.75
    phase_offsets: [0.0, 0.5, 0.25, 0.75]
  pace:                       # lateral pairs FR+RR and FL+RL
    period_s: 0.4
    duty_factor: 0.5
    phase_offsets: [0.0, 0.5, 0.0, 0.5]

walking_gait: trot            # gait after the balance phase

swing:
  height_m: 0.08              # apex above the ground
  velocity_gain_s: 0.03       # Raibert feedback k (v - v_cmd)
  centrifugal_term: true      # + 0.5 h/g (v x omega_cmd)
  max_step_offset_m: 0.25     # foothold stays within this of the shoulder (horizontal)
  touchdown_depth_m: 0.005    # aim slightly below the ground for a firm landing

leg_control:
  swing_kp_npm: [600.0, 600.0, 600.0]      # Cartesian PD on the swing foot, body frame
  swing_kd_nspm: [12.0, 12.0, 12.0]
  swing_feedforward_mass_kg: 0.3           # distal leg mass lumped at the foot (a_des feed-forward)
  gravity_compensation: true               # leg links' own weight (the MPC lumps every mass in the trunk)
  stance_kd_nspm: [30.0, 30.0, 30.0]    # damping of the base motion through planted feet (1 kHz)
  joint_kd_nms: 0.0

start:                        # walking controller start-up and command limits
  default_height_m: 0.38      # trunk-centre height above the ground
  stand_up_s: 1.0             # joint PD from the initial joints to the nominal stance
  stand_up_kp_nm_per_rad: 150.0
  stand_up_kd_nms_per_rad: 4.0
  balance_s: 0.5              # four-foot MPC balance before the gait starts
  height_ramp_s: 0.5          # reference height ramps from the measured one
  nominal_foot_x_m: 0.0       # nominal foot x offset from the shoulder
  max_speed_mps: 1.5
  max_yaw_rate_radps: 2.0
  max_accel_mps2: 1.0         # rate limit of the commanded velocity
  max_yaw_accel_radps2: 2.0
  max_position_lag_m: 0.1     # integrated reference xy stays within this of the base
  max_yaw_lag_rad: 0.2        # and its yaw within this
  # Integral action on the trunk height: the MPC penalises absolute forces, so
  # it settles slightly off its height reference; the reference is offset by the
  # integrated error (bounded).
  height_integral_gain_per_s: 2.0
  height_integral_limit_m: 0.04
  com_offset: true            # the MPC's rigid body sits at the whole-robot CoM, not the trunk centre
  com_arm_q_rad: 0.0          # arm angle for that CoM when no arm driver reports one (matches held_arm)

goal:                         # limits of a LocomotionGoal (locomotion/locomotion_goal.hpp)
  min_height_m: 0.15          # trunk height references are clamped to [min, max]
  max_height_m: 0.6
  max_body_angle_rad: 0.4     # |roll| and |pitch| references
  max_body_offset_m: 0.1      # horizontal trunk offset from the path (norm)
  walk_to_pose:               # v = clamp(gain * error) towards the target pose
    position_gain_per_s: 1.0
    yaw_gain_per_s: 1.0
  follow_plan:                # walking along a manipulation plan (the door push, runtime/door_motion.cpp)
    # v = path velocity + position_gain x (plan - reference) + this x (plan - estimated trunk):
    # the trunk's own error from the plan, which the door's reaction makes (docs/planner.md).
    tracking_gain_per_s: 4.0

arm:                          # the core's arm setpoint when the goal tracks a target (not hold)
  kp_nm_per_rad: 60.0         # used when the goal gives no gains
  kd_nms_per_rad: 2.0
  gravity_feedforward: true   # add the link's own weight torque, -m g (L/2) cos(q + pitch)
