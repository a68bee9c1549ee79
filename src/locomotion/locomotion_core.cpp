#include "locoman/locomotion/locomotion_core.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "locoman/core/error.hpp"
#include "locoman/core/hash.hpp"
#include "locoman/core/rotation.hpp"

namespace locoman {
namespace {

double clampAbs(double v, double lim) { return std::min(lim, std::max(-lim, v)); }

// Moves `value` towards `target` by at most `step`.
double rateLimit(double value, double target, double step) { return value + clampAbs(target - value, step); }

double finiteOr(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

Vec3 yawRotate(double yaw, double x, double y) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Vec3(c * x - s * y, s * x + c * y, 0.0);
}

BaseKinematics kinematicsOf(const BaseStateEstimate& b) {
  BaseKinematics base;
  base.position_m = b.position_m;
  base.velocity_mps = b.velocity_mps;
  base.omega_radps = b.omega_radps;
  base.R = rotationFromEuler(b.rpy_rad);
  return base;
}

}  // namespace

namespace {
const char* const kLocomotionModeNames[] = {"stand", "velocity", "walk_to_pose"};
const char* const kManipulationPointNames[] = {"gripper", "given"};
}  // namespace

EnumNames enumNames(ManipulationPoint) { return enumNamesOf<ManipulationPoint::kGiven>(kManipulationPointNames); }

EnumNames enumNames(LocomotionMode) { return enumNamesOf<LocomotionMode::kWalkToPose>(kLocomotionModeNames); }

const char* locomotionModeName(LocomotionMode mode) {
  return enumNames(mode).nameOr(static_cast<int>(mode), "unknown");
}

LocomotionCore::LocomotionCore(const RobotModel& model, const LocomotionConfig& loco, const MpcConfig& mpc)
    : model_(model), loco_(loco), mpc_config_(mpc), mpc_(model, mpc_config_), legs_(model, loco.leg), s_(loco.gaits) {
  const double dt_ticks = mpc.dt_s / loco.tick_s;
  if (std::abs(dt_ticks - std::round(dt_ticks)) > 1e-6 || dt_ticks < 1.0)
    throw Error("locomotion core: the MPC step dt_s = " + std::to_string(mpc.dt_s) +
                " s is not a whole number of ticks of " + std::to_string(loco.tick_s) + " s");
  dt_ticks_ = static_cast<std::int64_t>(std::llround(dt_ticks));
  if (mpc.horizon < 1 || mpc.horizon > kMpcMaxHorizon)
    throw Error("locomotion core: MPC horizon " + std::to_string(mpc.horizon) + " outside [1, " +
                std::to_string(kMpcMaxHorizon) + "]");
  if (mpc.solve_every_ticks < 1) throw Error("locomotion core: solve_every_ticks must be at least 1");

  const double foot_r = model.config().legs.foot_radius_m;
  const double weight_per_leg_n = model.totalMass() * model.gravity() / kNumLegs;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    shoulder_body_[leg] = legs_.shoulderInBody(leg) + Vec3(loco.start.nominal_foot_x_m, 0.0, 0.0);
    // Nominal stance: foot centre under the shoulder, one foot radius above the ground.
    const Vec3 foot_in_hip = shoulder_body_[leg] - model.hipOffset(leg) +
                             Vec3(0.0, 0.0, -(loco.start.default_height_m - foot_r));
    Vec3 q;
    if (!model.inverseKinematics(leg, foot_in_hip, q))
      throw Error("locomotion core: default_height_m " + std::to_string(loco.start.default_height_m) +
                  " m is out of the legs' reach");
    stand_q_[leg] = q;
    stand_tau_ff_[leg] = legs_.stanceTorque(leg, q, Mat3::Identity(), Vec3(0.0, 0.0, weight_per_leg_n));
  }
  s_.gait.reset(GaitType::kStand, 0);
  s_.mpc = mpc_.state();
}

void LocomotionCore::restoreState(const State& state) {
  s_ = state;
  mpc_.restoreState(state.mpc);
}

ArmSetpoint LocomotionCore::armSetpoint(const LocomotionGoal& goal, const LocomotionInput& in) const {
  ArmSetpoint a;
  a.enable = goal.arm.enable;
  a.hold = goal.arm.hold;
  if (a.hold) return a;
  a.q_rad = goal.arm.q_rad;
  a.qd_radps = goal.arm.qd_radps;
  a.kp_nm_per_rad = goal.arm.has_gains ? goal.arm.kp_nm_per_rad : loco_.arm.kp_nm_per_rad;
  a.kd_nms_per_rad = goal.arm.has_gains ? goal.arm.kd_nms_per_rad : loco_.arm.kd_nms_per_rad;
  a.tau_ff_nm = goal.arm.tau_ff_nm;
  if (loco_.arm.gravity_feedforward) {
    // The link's weight at mid-link pulls the gripper down (q > 0): hold it with -m g (L/2) cos(q + pitch).
    const ArmConfig& arm = model_.config().arm;
    const double pitch = std::isfinite(in.base.rpy_rad.y()) ? in.base.rpy_rad.y() : 0.0;
    a.tau_ff_nm -= arm.link_mass_kg * model_.gravity() * 0.5 * arm.link_length_m * std::cos(a.q_rad + pitch);
  }
  return a;
}

void LocomotionCore::step(const LocomotionInput& in, const LocomotionGoal& goal, LocomotionOutput& out) {
  State& s = s_;
  if (!s.started) {
    s.started = true;
    s.first_tick = in.tick;
    s.q_start = in.q_rad;
  }
  out.arm = armSetpoint(goal, in);
  // Ticks since the first step (a tick from before the first one counts as 0).
  const std::uint64_t t = in.tick > s.first_tick ? in.tick - s.first_tick : 0;

  if (t < static_cast<std::uint64_t>(loco_.start.stand_up_ticks)) {
    standUp(t, out);
    out.phase = kStandUp;
  } else if (!estimateUsable(in)) {
    // Without a base estimate the MPC cannot run: hold the nominal stance with joint PD.
    ++s.diag.invalid_estimate_ticks;
    holdJoints(out);
    out.phase = kHoldNoEstimate;
  } else {
    if (!s.mpc_started) startMpcPhase(in);
    if (!s.goal_phase && t >= goalStartTick()) s.goal_phase = true;

    // Walk to pose: distance to the target, reached latch (cleared on a new target).
    const bool to_pose = goal.mode == LocomotionMode::kWalkToPose;
    if (to_pose) {
      const PoseTarget& p = goal.pose;
      if (!s.pose_active || p.x_m != s.pose_x_m || p.y_m != s.pose_y_m || p.yaw_rad != s.pose_yaw_rad)
        s.pose_reached = false;
      s.pose_x_m = p.x_m;
      s.pose_y_m = p.y_m;
      s.pose_yaw_rad = p.yaw_rad;
      const double d = std::hypot(p.x_m - in.base.position_m.x(), p.y_m - in.base.position_m.y());
      const double e_yaw = wrapAngle(p.yaw_rad - in.base.rpy_rad.z());
      s.diag.goal_distance_m = std::isfinite(d) ? d : 0.0;
      s.diag.goal_yaw_error_rad = std::isfinite(e_yaw) ? e_yaw : 0.0;
      if (s.goal_phase && !s.pose_reached && d <= p.position_tolerance_m && std::abs(e_yaw) <= p.yaw_tolerance_rad)
        s.pose_reached = true;
    } else {
      s.pose_reached = false;
      s.diag.goal_distance_m = 0.0;
      s.diag.goal_yaw_error_rad = 0.0;
    }
    s.pose_active = to_pose;

    const bool moving = s.goal_phase && goal.mode != LocomotionMode::kStand && !(to_pose && s.pose_reached);
    if (s.goal_phase) s.gait.requestGait(moving ? goal.gait : GaitType::kStand);
    s.gait.update(in.tick);
    updateCommand(in, goalVelocity(in, goal, moving), goalHeight(goal, 0));
    if (to_pose && s.goal_phase) {
      // Near the target the reference pose is the target itself, so the trunk
      // settles on it when the gait stops (the velocity alone leaves the lag).
      const PoseTarget& p = goal.pose;
      const double yaw = in.base.rpy_rad.z();
      if (std::hypot(p.x_m - in.base.position_m.x(), p.y_m - in.base.position_m.y()) <= loco_.start.max_position_lag_m) {
        s.p_des.x() = p.x_m;
        s.p_des.y() = p.y_m;
      }
      const double e_yaw = wrapAngle(p.yaw_rad - yaw);
      if (std::abs(e_yaw) <= loco_.start.max_yaw_lag_rad) s.yaw_des = yaw + e_yaw;
    }
    const BaseKinematics base = kinematicsOf(in.base);
    updateFootholds(in, goal, base, referenceHeight(goalHeight(goal, 0), in.tick));

    std::array<bool, kNumLegs> contact{};
    for (int leg = 0; leg < kNumLegs; ++leg) contact[leg] = s.gait.inStance(leg);
    const bool contact_changed = s.have_plan && contact != s.last_solve_contact;
    const auto every = static_cast<std::uint64_t>(mpc_config_.solve_every_ticks);
    if (!solves_suppressed_ && (!s.have_plan || contact_changed || in.tick - s.plan_tick >= every)) {
      if (contact_changed && in.tick - s.plan_tick < every) ++s.diag.contact_change_solves;
      buildMpcInput(in, goal, base, in.tick);
      mpc_.solve(s.mpc_in, s.plan);
      s.mpc = mpc_.state();
      s.plan_tick = in.tick;
      s.have_plan = true;
      s.last_solve_contact = contact;
      s.diag.manipulation_force = s.mpc_in.has_manipulation_force ? 1u : 0u;
    }
    runLegs(in, base, in.tick, out);
    out.phase = s.goal_phase ? kGoal : kBalance;
  }
  s.diag.mode = static_cast<std::int32_t>(goal.mode);
  s.diag.goal_reached = s.pose_reached ? 1u : 0u;
  s.diag.gait = static_cast<std::int32_t>(s.gait.gait());
  s.diag.stance_mask = 0;
  for (int leg = 0; leg < kNumLegs; ++leg)
    if (s.gait.inStance(leg)) s.diag.stance_mask |= 1u << leg;
  out.mpc = mpc_.diagnostics();
  out.diag = s.diag;
}

bool LocomotionCore::estimateUsable(const LocomotionInput& in) {
  if (!in.base.valid) return false;
  const BaseStateEstimate& b = in.base;
  if (!b.position_m.allFinite() || !b.rpy_rad.allFinite() || !b.velocity_mps.allFinite() ||
      !b.omega_radps.allFinite())
    return false;
  for (int i = 0; i < kNumLegJoints; ++i)
    if (!std::isfinite(in.q_rad[i]) || !std::isfinite(in.qd_radps[i])) return false;
  return true;
}

void LocomotionCore::standUp(std::uint64_t t, LocomotionOutput& out) const {
  const double x = static_cast<double>(t) / static_cast<double>(loco_.start.stand_up_ticks);
  const double sc = 0.5 - 0.5 * std::cos(M_PI * std::min(1.0, x));
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const int i = leg * kJointsPerLeg + j;
      JointCommand& c = out.joints[i];
      c.q_des_rad = s_.q_start[i] + sc * (stand_q_[leg][j] - s_.q_start[i]);
      c.qd_des_radps = 0.0;
      c.kp_nm_per_rad = loco_.start.stand_up_kp_nm_per_rad;
      c.kd_nms_per_rad = loco_.start.stand_up_kd_nms_per_rad;
      c.tau_ff_nm = sc * stand_tau_ff_[leg][j];
    }
  }
}

void LocomotionCore::holdJoints(LocomotionOutput& out) const {
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      JointCommand& c = out.joints[leg * kJointsPerLeg + j];
      c.q_des_rad = stand_q_[leg][j];
      c.qd_des_radps = 0.0;
      c.kp_nm_per_rad = loco_.start.stand_up_kp_nm_per_rad;
      c.kd_nms_per_rad = loco_.start.stand_up_kd_nms_per_rad;
      c.tau_ff_nm = stand_tau_ff_[leg][j];
    }
  }
}

void LocomotionCore::startMpcPhase(const LocomotionInput& in) {
  State& s = s_;
  s.mpc_started = true;
  BaseKinematics base;
  base.position_m = in.base.position_m;
  base.R = rotationFromEuler(in.base.rpy_rad);
  double z = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(in.q_rad[leg * 3], in.q_rad[leg * 3 + 1], in.q_rad[leg * 3 + 2]);
    z += legs_.footPositionWorld(leg, q, base).z();
  }
  // Flat ground: its height from the four standing feet (foot centres sit one radius above it).
  s.ground_z_m = z / kNumLegs - model_.config().legs.foot_radius_m;
  s.start_height_m = in.base.position_m.z() - s.ground_z_m;
  s.p_des = in.base.position_m;
  s.yaw_des = in.base.rpy_rad.z();
  s.cmd = Vec3::Zero();
  s.height_offset_m = 0.0;
  s.gait.reset(GaitType::kStand, in.tick);
  s.balance_start_tick = in.tick;
  for (int leg = 0; leg < kNumLegs; ++leg) s.in_swing[leg] = false;
}

Vec3 LocomotionCore::goalVelocity(const LocomotionInput& in, const LocomotionGoal& goal, bool moving) {
  const WalkStartConfig& c = loco_.start;
  Vec3 target = Vec3::Zero();
  if (!moving) return target;
  if (goal.mode == LocomotionMode::kVelocity) {
    target.x() = clampAbs(std::isfinite(goal.vx_mps) ? goal.vx_mps : 0.0, c.max_speed_mps);
    target.y() = clampAbs(std::isfinite(goal.vy_mps) ? goal.vy_mps : 0.0, c.max_speed_mps);
    target.z() = clampAbs(std::isfinite(goal.yaw_rate_radps) ? goal.yaw_rate_radps : 0.0, c.max_yaw_rate_radps);
  } else if (goal.mode == LocomotionMode::kWalkToPose) {
    const PoseTarget& p = goal.pose;
    const double yaw = in.base.rpy_rad.z();
    // Proportional approach in the yaw-aligned frame, speed bounded by the target's and the config's limits.
    const Vec3 e = yawRotate(-yaw, p.x_m - in.base.position_m.x(), p.y_m - in.base.position_m.y());
    Vec3 v = loco_.goal.position_gain_per_s * e;
    const double v_max = std::min(finiteOr(std::abs(p.max_speed_mps), 0.0), c.max_speed_mps);
    const double n = v.norm();
    if (n > v_max && n > 0.0) v *= v_max / n;
    const double w_max = std::min(finiteOr(std::abs(p.max_yaw_rate_radps), 0.0), c.max_yaw_rate_radps);
    const double w = clampAbs(loco_.goal.yaw_gain_per_s * wrapAngle(p.yaw_rad - yaw), w_max);
    if (v.allFinite() && std::isfinite(w)) target = Vec3(v.x(), v.y(), w);
  }
  return target;
}

void LocomotionCore::updateCommand(const LocomotionInput& in, const Vec3& target, double target_height_m) {
  State& s = s_;
  const WalkStartConfig& c = loco_.start;
  const double dv = c.max_accel_mps2 * loco_.tick_s, dw = c.max_yaw_accel_radps2 * loco_.tick_s;
  s.cmd.x() = rateLimit(s.cmd.x(), target.x(), dv);
  s.cmd.y() = rateLimit(s.cmd.y(), target.y(), dv);
  s.cmd.z() = rateLimit(s.cmd.z(), target.z(), dw);

  // Integrate the reference pose; keep it within a bounded lag of the base so a
  // push or a slip cannot wind up an ever larger correction.
  s.p_des += yawRotate(s.yaw_des, s.cmd.x(), s.cmd.y()) * loco_.tick_s;
  s.yaw_des += s.cmd.z() * loco_.tick_s;
  const double yaw = in.base.rpy_rad.z();
  s.yaw_des = yaw + clampAbs(wrapAngle(s.yaw_des - yaw), c.max_yaw_lag_rad);
  Vec3 d = s.p_des - in.base.position_m;
  d.z() = 0.0;
  const double n = d.norm();
  if (n > c.max_position_lag_m && n > 0.0) d *= c.max_position_lag_m / n;
  s.p_des = in.base.position_m + d;

  const double h_err = target_height_m - (in.base.position_m.z() - s.ground_z_m);
  s.height_offset_m = clampAbs(s.height_offset_m + c.height_integral_gain_per_s * h_err * loco_.tick_s,
                               c.height_integral_limit_m);
}

double LocomotionCore::goalHeight(const LocomotionGoal& goal, int k) const {
  const GoalConfig& g = loco_.goal;
  if (goal.has_body_reference) {
    const double h = goal.body[k].height_m;
    return std::isfinite(h) ? std::min(g.max_height_m, std::max(g.min_height_m, h)) : loco_.start.default_height_m;
  }
  return goal.height_m > 0.0 && std::isfinite(goal.height_m)
             ? std::min(g.max_height_m, std::max(g.min_height_m, goal.height_m))
             : loco_.start.default_height_m;
}

double LocomotionCore::referenceHeight(double target_height_m, std::uint64_t tick) const {
  const std::int64_t ramp = loco_.start.height_ramp_ticks;
  const double x = ramp > 0 ? std::min(1.0, static_cast<double>(tick - s_.balance_start_tick) / static_cast<double>(ramp))
                            : 1.0;
  return s_.start_height_m + x * (target_height_m - s_.start_height_m) + s_.height_offset_m;
}

Vec3 LocomotionCore::footholdShift(const LocomotionGoal& goal) {
  const Vec3& d = goal.foothold_shift_body_m;
  if (!std::isfinite(d.x()) || !std::isfinite(d.y())) return Vec3::Zero();
  return Vec3(d.x(), d.y(), 0.0);
}

void LocomotionCore::updateFootholds(const LocomotionInput& in, const LocomotionGoal& goal, const BaseKinematics& base,
                                     double height_m) {
  State& s = s_;
  const Vec3 shift = footholdShift(goal);
  const Vec3 v_cmd_world = yawRotate(in.base.rpy_rad.z(), s.cmd.x(), s.cmd.y());
  const double swing_s = static_cast<double>(s.gait.swingTicks()) * loco_.tick_s;
  const double stance_s = static_cast<double>(s.gait.stanceTicks()) * loco_.tick_s;
  const double foot_z = s.ground_z_m + model_.config().legs.foot_radius_m;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (s.gait.inStance(leg)) {
      s.in_swing[leg] = false;
      continue;
    }
    if (!s.in_swing[leg]) {
      s.in_swing[leg] = true;
      const Vec3 q(in.q_rad[leg * 3], in.q_rad[leg * 3 + 1], in.q_rad[leg * 3 + 2]);
      s.swing[leg].start(legs_.footPositionWorld(leg, q, base), loco_.swing.height_m, swing_s);
    }
    FootholdInput f;
    f.shoulder_m = base.position_m + base.R * (shoulder_body_[leg] + shift);
    f.base_position_m = base.position_m;
    f.base_velocity_mps = base.velocity_mps;
    f.command_velocity_mps = v_cmd_world;
    f.command_yaw_rate_radps = s.cmd.z();
    f.swing_time_left_s = static_cast<double>(s.gait.leg(leg).ticks_left) * loco_.tick_s;
    f.stance_duration_s = stance_s;
    f.height_m = height_m;
    f.gravity_mps2 = model_.gravity();
    f.ground_z_m = foot_z;
    s.swing[leg].setTouchdown(raibertFoothold(f, loco_.swing));
  }
}

void LocomotionCore::buildMpcInput(const LocomotionInput& in, const LocomotionGoal& goal,
                                   const BaseKinematics& base, std::uint64_t tick) {
  State& s = s_;
  const int N = mpc_config_.horizon;
  const double dt = mpc_config_.dt_s;
  MpcInput& m = s.mpc_in;
  // The MPC's rigid body sits at the whole-robot CoM (offset c from the trunk centre, body frame).
  const double arm_q = in.arm_valid && std::isfinite(in.arm_q_rad) ? in.arm_q_rad : loco_.start.com_arm_q_rad;
  Vec3 com = Vec3::Zero();
  if (loco_.start.com_offset) com = legs_.centerOfMassInBody(in.q_rad, arm_q);
  const Vec3 c_world = base.R * com;
  m.state.rpy_rad = in.base.rpy_rad;
  m.state.position_m = in.base.position_m + c_world;
  m.state.omega_world_radps = in.base.omega_radps;
  m.state.velocity_world_mps = in.base.velocity_mps + in.base.omega_radps.cross(c_world);
  s.gait.contactSchedule(tick, N, dt_ticks_, m.contact.data());

  // The reference starts at the measured base and closes the gap to the
  // integrated desired pose linearly over the horizon. The MPC takes its lever
  // arms for steps k >= 1 from the reference, so it must stay near the path
  // the robot can actually follow.
  const bool body = goal.has_body_reference;
  const GoalConfig& gc = loco_.goal;
  const Vec3 p_now = in.base.position_m;
  const double yaw_now = in.base.rpy_rad.z();
  Vec3 e_p = s.p_des - p_now;
  e_p.z() = 0.0;
  const double e_yaw = wrapAngle(s.yaw_des - yaw_now);
  const double horizon_s = N * dt;
  Vec3 p = p_now;
  double yaw = yaw_now;
  std::array<Vec3, kMpcMaxHorizon> body_offset{};  // horizontal trunk offset from the path, world
  std::array<Vec3, kMpcMaxHorizon> c_ref_world{};  // CoM offset at the reference attitude, world
  for (int k = 0; k < N; ++k) {
    const double b = static_cast<double>(k + 1) / N;
    const Vec3 v = yawRotate(yaw, s.cmd.x(), s.cmd.y());
    p += v * dt;
    yaw += s.cmd.z() * dt;
    const double z_ref = s.ground_z_m + referenceHeight(goalHeight(goal, k), tick);
    MpcState& r = m.reference[k];
    r.omega_world_radps = Vec3(0.0, 0.0, s.cmd.z() + e_yaw / horizon_s);
    if (!body) {
      r.rpy_rad = Vec3(0.0, 0.0, yaw + b * e_yaw);
      const Vec3 c_ref = yawRotate(r.rpy_rad.z(), com.x(), com.y()) + Vec3(0.0, 0.0, com.z());
      r.position_m = Vec3(p.x() + b * e_p.x(), p.y() + b * e_p.y(), z_ref) + c_ref;
      r.velocity_world_mps = v + e_p / horizon_s + r.omega_world_radps.cross(c_ref);
      c_ref_world[k] = c_ref;
      body_offset[k].setZero();
    } else {
      const BodyReference& br = goal.body[k];
      const double roll = clampAbs(finiteOr(br.roll_rad, 0.0), gc.max_body_angle_rad);
      const double pitch = clampAbs(finiteOr(br.pitch_rad, 0.0), gc.max_body_angle_rad);
      r.rpy_rad = Vec3(roll, pitch, yaw + b * e_yaw + finiteOr(br.yaw_offset_rad, 0.0));
      const Vec3 c_ref = rotationFromEuler(r.rpy_rad) * com;
      Vec3 off = yawRotate(r.rpy_rad.z(), finiteOr(br.offset_x_m, 0.0), finiteOr(br.offset_y_m, 0.0));
      const double n = off.norm();
      if (n > gc.max_body_offset_m && n > 0.0) off *= gc.max_body_offset_m / n;
      r.position_m = Vec3(p.x() + b * e_p.x(), p.y() + b * e_p.y(), z_ref) + off + c_ref;
      r.velocity_world_mps = v + e_p / horizon_s + r.omega_world_radps.cross(c_ref);
      c_ref_world[k] = c_ref;
      body_offset[k] = off;
    }
  }

  // Manipulation force (eq:fm_constr) and where it acts.
  m.has_manipulation_force = goal.has_manipulation_force;
  if (m.has_manipulation_force) {
    const Vec3 gripper_body = model_.gripperPositionInBody(arm_q);
    for (int k = 0; k < N; ++k) {
      m.manipulation_force_world_n[k] = goal.manipulation_force_world_n[k];
      if (goal.manipulation_point == ManipulationPoint::kGiven) {
        m.gripper_position_world_m[k] = goal.manipulation_point_world_m[k];
      } else {
        const MpcState& r = m.reference[k];
        const Vec3 trunk = r.position_m - c_ref_world[k];
        m.gripper_position_world_m[k] = trunk + rotationFromEuler(r.rpy_rad) * gripper_body;
      }
    }
  }

  const double foot_z = s.ground_z_m + model_.config().legs.foot_radius_m;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(in.q_rad[leg * 3], in.q_rad[leg * 3 + 1], in.q_rad[leg * 3 + 2]);
    const Vec3 foot_now = legs_.footPositionWorld(leg, q, base);
    const bool swinging_now = !s.gait.inStance(leg);
    int swings_seen = swinging_now ? 1 : 0;
    bool prev_contact = !swinging_now;
    for (int k = 0; k < N; ++k) {
      const bool c = m.contact[k][leg];
      if (!c && prev_contact) ++swings_seen;
      prev_contact = c;
      Vec3 foot = foot_now;
      if (c && swings_seen == 1 && swinging_now) {
        foot = s.swing[leg].touchdown();  // this swing's planned foothold
      } else if (c && swings_seen >= 1 && !(swings_seen == 1 && swinging_now)) {
        // A later step: the neutral point under the reference shoulder on the path (without the body offset).
        const MpcState& r = m.reference[k];
        const Vec3 sh = shoulder_body_[leg] + footholdShift(goal) - com;  // reference positions are CoM positions
        const Vec3 path = r.position_m - body_offset[k];
        foot = Vec3(path.x(), path.y(), foot_z) + yawRotate(r.rpy_rad.z(), sh.x(), sh.y());
      }
      m.foot_position_world_m[k][leg] = foot;
    }
  }
}

void LocomotionCore::runLegs(const LocomotionInput& in, const BaseKinematics& base, std::uint64_t tick,
                             LocomotionOutput& out) {
  State& s = s_;
  const int N = mpc_config_.horizon;
  const int k = static_cast<int>(std::min<std::uint64_t>((tick - s.plan_tick) / static_cast<std::uint64_t>(dt_ticks_),
                                                         static_cast<std::uint64_t>(N - 1)));
  // Stance damping target: the commanded base motion (yaw-aligned command in the world).
  const Vec3 v_ref = yawRotate(in.base.rpy_rad.z(), s.cmd.x(), s.cmd.y());
  const Vec3 omega_ref(0.0, 0.0, s.cmd.z());
  bool clamped = false;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(in.q_rad[leg * 3], in.q_rad[leg * 3 + 1], in.q_rad[leg * 3 + 2]);
    const Vec3 qd(in.qd_radps[leg * 3], in.qd_radps[leg * 3 + 1], in.qd_radps[leg * 3 + 2]);
    Vec3 tau;
    double kd = 0.0;
    if (s.gait.inStance(leg)) {
      tau = legs_.stanceTorqueDamped(leg, q, qd, base, v_ref, omega_ref, s.plan.force_world_n[k][leg]);
    } else {
      const FootReference ref = s.swing[leg].evaluate(s.gait.swingPhase(leg));
      tau = legs_.swingTorque(leg, q, qd, base, ref);
      kd = loco_.leg.joint_kd_nms;
      const double err = (legs_.footPositionWorld(leg, q, base) - ref.position_m).norm();
      if (err > s.diag.max_swing_error_m) s.diag.max_swing_error_m = err;
    }
    clamped = legs_.clampTorque(tau) || clamped;
    for (int j = 0; j < kJointsPerLeg; ++j) {
      JointCommand& c = out.joints[leg * kJointsPerLeg + j];
      c.tau_ff_nm = tau[j];
      c.q_des_rad = q[j];
      c.qd_des_radps = 0.0;
      c.kp_nm_per_rad = 0.0;
      c.kd_nms_per_rad = kd;
    }
  }
  if (clamped) ++s.diag.clamped_ticks;
}

namespace {

void hashMpcState(FieldHasher& x, const MpcState& st) {
  x.vec3(st.rpy_rad);
  x.vec3(st.position_m);
  x.vec3(st.omega_world_radps);
  x.vec3(st.velocity_world_mps);
}

void hashPlan(FieldHasher& x, const MpcOutput& o) {
  for (const Vec3& f : o.foot_force_world_n) x.vec3(f);
  for (const auto& step : o.force_world_n)
    for (const Vec3& f : step) x.vec3(f);
  for (const Vec3& f : o.manipulation_force_world_n) x.vec3(f);
  for (const MpcState& st : o.predicted) hashMpcState(x, st);
  x.i64(o.horizon);
  x.i64(static_cast<std::int64_t>(o.status));
  x.i64(o.iterations);
  x.f64(o.cost);
  x.flag(o.reused_previous);
  x.i64(o.stance_variables);
}

void hashDiag(FieldHasher& x, const LocomotionDiagnostics& d) {
  x.i64(d.gait);
  x.u64(d.stance_mask);
  x.u64(d.clamped_ticks);
  x.u64(d.invalid_estimate_ticks);
  x.u64(d.contact_change_solves);
  x.f64(d.max_swing_error_m);
  x.i64(d.mode);
  x.u64(d.goal_reached);
  x.f64(d.goal_distance_m);
  x.f64(d.goal_yaw_error_rad);
  x.u64(d.manipulation_force);
}

}  // namespace

std::uint64_t LocomotionCore::stateHash(const State& s) {
  FieldHasher x;
  x.flag(s.started);
  x.flag(s.mpc_started);
  x.flag(s.goal_phase);
  x.u64(s.first_tick);
  x.u64(s.balance_start_tick);
  for (double q : s.q_start) x.f64(q);
  x.f64(s.start_height_m);
  x.f64(s.ground_z_m);
  x.vec3(s.cmd);
  x.vec3(s.p_des);
  x.f64(s.yaw_des);
  x.f64(s.height_offset_m);
  s.gait.hashInto(x.h);
  for (const SwingTrajectory& sw : s.swing) {
    x.vec3(sw.liftoff());
    x.vec3(sw.touchdown());
    x.f64(sw.apexHeightM());
    x.f64(sw.durationS());
  }
  for (bool b : s.in_swing) x.flag(b);
  // The MPC input of the latest solve.
  const MpcInput& m = s.mpc_in;
  hashMpcState(x, m.state);
  for (const auto& step : m.foot_position_world_m)
    for (const Vec3& f : step) x.vec3(f);
  for (const auto& step : m.contact)
    for (bool c : step) x.flag(c);
  for (const MpcState& r : m.reference) hashMpcState(x, r);
  x.flag(m.has_manipulation_force);
  for (const Vec3& f : m.manipulation_force_world_n) x.vec3(f);
  for (const Vec3& g : m.gripper_position_world_m) x.vec3(g);
  hashPlan(x, s.plan);
  x.u64(s.plan_tick);
  x.flag(s.have_plan);
  for (bool c : s.last_solve_contact) x.flag(c);
  hashPlan(x, s.mpc.previous);
  x.flag(s.mpc.has_previous);
  const MpcDiagnostics& md = s.mpc.diagnostics;
  x.u64(md.solves);
  x.u64(md.failures);
  x.i64(md.last_status);
  x.i64(md.last_iterations);
  x.u64(md.consecutive_failures);
  x.f64(md.last_cost);
  x.flag(s.pose_reached);
  x.flag(s.pose_active);
  x.f64(s.pose_x_m);
  x.f64(s.pose_y_m);
  x.f64(s.pose_yaw_rad);
  hashDiag(x, s.diag);
  return x.h;
}

}  // namespace locoman
