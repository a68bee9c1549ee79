#include "locoman/runtime/walk_controller.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "locoman/core/error.hpp"
#include "locoman/core/rotation.hpp"

namespace locoman {
namespace {

double clampAbs(double v, double lim) { return std::min(lim, std::max(-lim, v)); }

// Moves `value` towards `target` by at most `step`.
double rateLimit(double value, double target, double step) { return value + clampAbs(target - value, step); }

Vec3 yawRotate(double yaw, double x, double y) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return Vec3(c * x - s * y, s * x + c * y, 0.0);
}

}  // namespace

WalkController::WalkController(const RobotModel& model, const LocomotionConfig& loco, const MpcConfig& mpc,
                               const ArmDriverConfig* arm_driver)
    : model_(model),
      loco_(loco),
      mpc_config_(mpc),
      mpc_(model, mpc_config_),
      gait_(loco.gaits),
      legs_(model, loco.leg) {
  const double dt_ticks = mpc.dt_s / loco.tick_s;
  if (std::abs(dt_ticks - std::round(dt_ticks)) > 1e-6 || dt_ticks < 1.0)
    throw Error("walk controller: the MPC step dt_s = " + std::to_string(mpc.dt_s) +
                " s is not a whole number of ticks of " + std::to_string(loco.tick_s) + " s");
  dt_ticks_ = static_cast<std::int64_t>(std::llround(dt_ticks));
  if (mpc.horizon < 1 || mpc.horizon > kMpcMaxHorizon)
    throw Error("walk controller: MPC horizon " + std::to_string(mpc.horizon) + " outside [1, " +
                std::to_string(kMpcMaxHorizon) + "]");
  if (mpc.solve_every_ticks < 1) throw Error("walk controller: solve_every_ticks must be at least 1");

  const double foot_r = model.config().legs.foot_radius_m;
  const double weight_per_leg_n = model.totalMass() * model.gravity() / kNumLegs;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    shoulder_body_[leg] = legs_.shoulderInBody(leg) + Vec3(loco.start.nominal_foot_x_m, 0.0, 0.0);
    // Nominal stance: foot centre under the shoulder, one foot radius above the ground.
    const Vec3 foot_in_hip = shoulder_body_[leg] - model.hipOffset(leg) +
                             Vec3(0.0, 0.0, -(loco.start.default_height_m - foot_r));
    Vec3 q;
    if (!model.inverseKinematics(leg, foot_in_hip, q))
      throw Error("walk controller: default_height_m " + std::to_string(loco.start.default_height_m) +
                  " m is out of the legs' reach");
    stand_q_[leg] = q;
    stand_tau_ff_[leg] = legs_.stanceTorque(leg, q, Mat3::Identity(), Vec3(0.0, 0.0, weight_per_leg_n));
  }
  if (arm_driver) arm_ = std::make_unique<ArmDriver>(model.config().arm.actuator, *arm_driver);
  gait_.reset(GaitType::kStand, 0);
}

void WalkController::step(const CycleInput& in, CycleOutput& out) {
  out.tick = in.tick;
  out.can_tx.clear();
  out.diag.events = 0;
  if (!started_) {
    started_ = true;
    first_tick_ = in.tick;
    q_start_ = in.q_rad;
  }
  // Ticks since the first step (a tick from before the first one counts as 0).
  const std::uint64_t t = in.tick > first_tick_ ? in.tick - first_tick_ : 0;

  if (arm_) {
    ArmCommand cmd;
    cmd.enable = true;
    cmd.hold = true;
    out.diag.events |= arm_->step(in.tick, in.can_rx, cmd, out.can_tx, out.diag.arm);
  }

  if (t < static_cast<std::uint64_t>(loco_.start.stand_up_ticks)) {
    standUp(in, t, out);
    out.phase = kStandUp;
  } else if (!estimateUsable(in)) {
    // Without a base estimate the MPC cannot run: hold the nominal stance with joint PD.
    ++diag_.invalid_estimate_ticks;
    holdJoints(in, out);
    out.phase = kHoldNoEstimate;
  } else {
    if (!mpc_started_) startMpcPhase(in);
    if (!walking_ && t >= walkStartTick()) walking_ = true;
    const bool stop = in.command.stop;
    if (walking_) gait_.requestGait(stop ? GaitType::kStand : loco_.walking_gait);
    gait_.update(in.tick);
    updateCommand(in, walking_ && !stop);
    BaseKinematics base;
    base.position_m = in.base.position_m;
    base.velocity_mps = in.base.velocity_mps;
    base.omega_radps = in.base.omega_radps;
    base.R = rotationFromEuler(in.base.rpy_rad);
    updateFootholds(in, base, in.tick);

    std::array<bool, kNumLegs> contact{};
    for (int leg = 0; leg < kNumLegs; ++leg) contact[leg] = gait_.inStance(leg);
    const bool contact_changed = have_plan_ && contact != last_solve_contact_;
    if (!solves_suppressed_ && (!have_plan_ || contact_changed ||
        in.tick - plan_tick_ >= static_cast<std::uint64_t>(mpc_config_.solve_every_ticks))) {
      if (contact_changed && in.tick - plan_tick_ < static_cast<std::uint64_t>(mpc_config_.solve_every_ticks))
        ++diag_.contact_change_solves;
      buildMpcInput(in, base, in.tick);
      mpc_.solve(mpc_in_, plan_);
      plan_tick_ = in.tick;
      have_plan_ = true;
      last_solve_contact_ = contact;
    }
    runLegs(in, base, in.tick, out);
    out.phase = walking_ ? kWalking : kBalance;
  }
  diag_.gait = static_cast<std::int32_t>(gait_.gait());
  diag_.stance_mask = 0;
  for (int leg = 0; leg < kNumLegs; ++leg)
    if (gait_.inStance(leg)) diag_.stance_mask |= 1u << leg;
  out.diag.mpc = mpc_.diagnostics();
  out.diag.loco = diag_;
}

bool WalkController::estimateUsable(const CycleInput& in) {
  if (!in.base.valid) return false;
  const BaseStateEstimate& b = in.base;
  if (!b.position_m.allFinite() || !b.rpy_rad.allFinite() || !b.velocity_mps.allFinite() ||
      !b.omega_radps.allFinite())
    return false;
  for (int i = 0; i < kNumLegJoints; ++i)
    if (!std::isfinite(in.q_rad[i]) || !std::isfinite(in.qd_radps[i])) return false;
  return true;
}

void WalkController::standUp(const CycleInput& in, std::uint64_t t, CycleOutput& out) {
  const double x = static_cast<double>(t) / static_cast<double>(loco_.start.stand_up_ticks);
  const double s = 0.5 - 0.5 * std::cos(M_PI * std::min(1.0, x));
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const int i = leg * kJointsPerLeg + j;
      JointCommand& c = out.joints[i];
      c.q_des_rad = q_start_[i] + s * (stand_q_[leg][j] - q_start_[i]);
      c.qd_des_radps = 0.0;
      c.kp_nm_per_rad = loco_.start.stand_up_kp_nm_per_rad;
      c.kd_nms_per_rad = loco_.start.stand_up_kd_nms_per_rad;
      c.tau_ff_nm = s * stand_tau_ff_[leg][j];
    }
  }
  (void)in;
}

void WalkController::holdJoints(const CycleInput& in, CycleOutput& out) {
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
  (void)in;
}

void WalkController::startMpcPhase(const CycleInput& in) {
  mpc_started_ = true;
  BaseKinematics base;
  base.position_m = in.base.position_m;
  base.R = rotationFromEuler(in.base.rpy_rad);
  double z = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(in.q_rad[leg * 3], in.q_rad[leg * 3 + 1], in.q_rad[leg * 3 + 2]);
    z += legs_.footPositionWorld(leg, q, base).z();
  }
  // Flat ground: its height from the four standing feet (foot centres sit one radius above it).
  ground_z_m_ = z / kNumLegs - model_.config().legs.foot_radius_m;
  start_height_m_ = in.base.position_m.z() - ground_z_m_;
  p_des_ = in.base.position_m;
  yaw_des_ = in.base.rpy_rad.z();
  cmd_ = Vec3::Zero();
  height_offset_m_ = 0.0;
  gait_.reset(GaitType::kStand, in.tick);
  balance_start_tick_ = in.tick;
  for (int leg = 0; leg < kNumLegs; ++leg) in_swing_[leg] = false;
}

void WalkController::updateCommand(const CycleInput& in, bool walking) {
  const WalkStartConfig& s = loco_.start;
  Vec3 target = Vec3::Zero();
  if (walking) {
    target.x() = clampAbs(std::isfinite(in.command.vx_mps) ? in.command.vx_mps : 0.0, s.max_speed_mps);
    target.y() = clampAbs(std::isfinite(in.command.vy_mps) ? in.command.vy_mps : 0.0, s.max_speed_mps);
    target.z() = clampAbs(std::isfinite(in.command.yaw_rate_radps) ? in.command.yaw_rate_radps : 0.0,
                          s.max_yaw_rate_radps);
  }
  const double dv = s.max_accel_mps2 * loco_.tick_s, dw = s.max_yaw_accel_radps2 * loco_.tick_s;
  cmd_.x() = rateLimit(cmd_.x(), target.x(), dv);
  cmd_.y() = rateLimit(cmd_.y(), target.y(), dv);
  cmd_.z() = rateLimit(cmd_.z(), target.z(), dw);

  // Integrate the reference pose; keep it within a bounded lag of the base so a
  // push or a slip cannot wind up an ever larger correction.
  p_des_ += yawRotate(yaw_des_, cmd_.x(), cmd_.y()) * loco_.tick_s;
  yaw_des_ += cmd_.z() * loco_.tick_s;
  const double yaw = in.base.rpy_rad.z();
  yaw_des_ = yaw + clampAbs(wrapAngle(yaw_des_ - yaw), s.max_yaw_lag_rad);
  Vec3 d = p_des_ - in.base.position_m;
  d.z() = 0.0;
  const double n = d.norm();
  if (n > s.max_position_lag_m && n > 0.0) d *= s.max_position_lag_m / n;
  p_des_ = in.base.position_m + d;

  const double h_err = targetHeight(in) - (in.base.position_m.z() - ground_z_m_);
  height_offset_m_ = clampAbs(height_offset_m_ + s.height_integral_gain_per_s * h_err * loco_.tick_s,
                              s.height_integral_limit_m);
}

double WalkController::targetHeight(const CycleInput& in) const {
  return in.command.height_m > 0.0 && std::isfinite(in.command.height_m)
             ? std::min(0.6, std::max(0.15, in.command.height_m))
             : loco_.start.default_height_m;
}

double WalkController::referenceHeight(const CycleInput& in, std::uint64_t tick) const {
  const double target = targetHeight(in);
  const std::int64_t ramp = loco_.start.height_ramp_ticks;
  const double x =
      ramp > 0 ? std::min(1.0, static_cast<double>(tick - balance_start_tick_) / static_cast<double>(ramp)) : 1.0;
  return start_height_m_ + x * (target - start_height_m_) + height_offset_m_;
}

void WalkController::updateFootholds(const CycleInput& in, const BaseKinematics& base, std::uint64_t tick) {
  const Vec3 v_cmd_world = yawRotate(in.base.rpy_rad.z(), cmd_.x(), cmd_.y());
  const double swing_s = static_cast<double>(gait_.swingTicks()) * loco_.tick_s;
  const double stance_s = static_cast<double>(gait_.stanceTicks()) * loco_.tick_s;
  const double foot_z = ground_z_m_ + model_.config().legs.foot_radius_m;
  const double height = referenceHeight(in, tick);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (gait_.inStance(leg)) {
      in_swing_[leg] = false;
      continue;
    }
    if (!in_swing_[leg]) {
      in_swing_[leg] = true;
      const Vec3 q(in.q_rad[leg * 3], in.q_rad[leg * 3 + 1], in.q_rad[leg * 3 + 2]);
      swing_[leg].start(legs_.footPositionWorld(leg, q, base), loco_.swing.height_m, swing_s);
    }
    FootholdInput f;
    f.shoulder_m = base.position_m + base.R * shoulder_body_[leg];
    f.base_position_m = base.position_m;
    f.base_velocity_mps = base.velocity_mps;
    f.command_velocity_mps = v_cmd_world;
    f.command_yaw_rate_radps = cmd_.z();
    f.swing_time_left_s = static_cast<double>(gait_.leg(leg).ticks_left) * loco_.tick_s;
    f.stance_duration_s = stance_s;
    f.height_m = height;
    f.gravity_mps2 = model_.gravity();
    f.ground_z_m = foot_z;
    swing_[leg].setTouchdown(raibertFoothold(f, loco_.swing));
  }
}

void WalkController::buildMpcInput(const CycleInput& in, const BaseKinematics& base, std::uint64_t tick) {
  const int N = mpc_config_.horizon;
  const double dt = mpc_config_.dt_s;
  MpcInput& m = mpc_in_;
  // The MPC's rigid body sits at the whole-robot CoM (offset c from the trunk centre, body frame).
  Vec3 com = Vec3::Zero();
  if (loco_.start.com_offset) {
    const double arm_q = (arm_ && arm_->joint().valid) ? arm_->joint().q_rad : loco_.start.com_arm_q_rad;
    com = legs_.centerOfMassInBody(in.q_rad, arm_q);
  }
  const Vec3 c_world = base.R * com;
  m.state.rpy_rad = in.base.rpy_rad;
  m.state.position_m = in.base.position_m + c_world;
  m.state.omega_world_radps = in.base.omega_radps;
  m.state.velocity_world_mps = in.base.velocity_mps + in.base.omega_radps.cross(c_world);
  m.has_manipulation_force = false;
  gait_.contactSchedule(tick, N, dt_ticks_, m.contact.data());

  const double z_ref = ground_z_m_ + referenceHeight(in, tick);
  // The reference starts at the measured base and closes the gap to the
  // integrated desired pose linearly over the horizon. The MPC takes its lever
  // arms for steps k >= 1 from the reference, so it must stay near the path
  // the robot can actually follow.
  const Vec3 p_now = in.base.position_m;
  const double yaw_now = in.base.rpy_rad.z();
  Vec3 e_p = p_des_ - p_now;
  e_p.z() = 0.0;
  const double e_yaw = wrapAngle(yaw_des_ - yaw_now);
  const double horizon_s = N * dt;
  Vec3 p = p_now;
  double yaw = yaw_now;
  for (int k = 0; k < N; ++k) {
    const double b = static_cast<double>(k + 1) / N;
    const Vec3 v = yawRotate(yaw, cmd_.x(), cmd_.y());
    p += v * dt;
    yaw += cmd_.z() * dt;
    MpcState& r = m.reference[k];
    r.rpy_rad = Vec3(0.0, 0.0, yaw + b * e_yaw);
    r.omega_world_radps = Vec3(0.0, 0.0, cmd_.z() + e_yaw / horizon_s);
    const Vec3 c_ref = yawRotate(r.rpy_rad.z(), com.x(), com.y()) + Vec3(0.0, 0.0, com.z());
    r.position_m = Vec3(p.x() + b * e_p.x(), p.y() + b * e_p.y(), z_ref) + c_ref;
    r.velocity_world_mps = v + e_p / horizon_s + r.omega_world_radps.cross(c_ref);
  }

  const double foot_z = ground_z_m_ + model_.config().legs.foot_radius_m;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(in.q_rad[leg * 3], in.q_rad[leg * 3 + 1], in.q_rad[leg * 3 + 2]);
    const Vec3 foot_now = legs_.footPositionWorld(leg, q, base);
    const bool swinging_now = !gait_.inStance(leg);
    int swings_seen = swinging_now ? 1 : 0;
    bool prev_contact = !swinging_now;
    for (int k = 0; k < N; ++k) {
      const bool c = m.contact[k][leg];
      if (!c && prev_contact) ++swings_seen;
      prev_contact = c;
      Vec3 foot = foot_now;
      if (c && swings_seen == 1 && swinging_now) {
        foot = swing_[leg].touchdown();  // this swing's planned foothold
      } else if (c && swings_seen >= 1 && !(swings_seen == 1 && swinging_now)) {
        // A later step: the neutral point under the reference shoulder.
        const MpcState& r = m.reference[k];
        const Vec3 s = shoulder_body_[leg] - com;  // reference positions are CoM positions
        foot = Vec3(r.position_m.x(), r.position_m.y(), foot_z) + yawRotate(r.rpy_rad.z(), s.x(), s.y());
      }
      m.foot_position_world_m[k][leg] = foot;
    }
  }
}

void WalkController::runLegs(const CycleInput& in, const BaseKinematics& base, std::uint64_t tick,
                             CycleOutput& out) {
  const int N = mpc_config_.horizon;
  const int k = static_cast<int>(std::min<std::uint64_t>((tick - plan_tick_) / static_cast<std::uint64_t>(dt_ticks_),
                                                         static_cast<std::uint64_t>(N - 1)));
  // Stance damping target: the commanded base motion (yaw-aligned command in the world).
  const Vec3 v_ref = yawRotate(in.base.rpy_rad.z(), cmd_.x(), cmd_.y());
  const Vec3 omega_ref(0.0, 0.0, cmd_.z());
  bool clamped = false;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(in.q_rad[leg * 3], in.q_rad[leg * 3 + 1], in.q_rad[leg * 3 + 2]);
    const Vec3 qd(in.qd_radps[leg * 3], in.qd_radps[leg * 3 + 1], in.qd_radps[leg * 3 + 2]);
    Vec3 tau;
    double kd = 0.0;
    if (gait_.inStance(leg)) {
      tau = legs_.stanceTorqueDamped(leg, q, qd, base, v_ref, omega_ref, plan_.force_world_n[k][leg]);
    } else {
      const FootReference ref = swing_[leg].evaluate(gait_.swingPhase(leg));
      tau = legs_.swingTorque(leg, q, qd, base, ref);
      kd = loco_.leg.joint_kd_nms;
      const double err = (legs_.footPositionWorld(leg, q, base) - ref.position_m).norm();
      if (err > diag_.max_swing_error_m) diag_.max_swing_error_m = err;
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
  if (clamped) ++diag_.clamped_ticks;
}

WalkMetrics::WalkMetrics(std::uint64_t from_tick, double height_m, double ground_z_m)
    : from_tick_(from_tick), height_m_(height_m), ground_z_m_(ground_z_m) {}

void WalkMetrics::onCycle(const CycleInput& in, const CycleOutput& out) {
  mpc_failures_ = out.diag.mpc.failures;
  mpc_solves_ = out.diag.mpc.solves;
  if (in.tick < from_tick_) return;
  const BaseStateEstimate& b = in.base;
  const double yaw = b.rpy_rad.z();
  const double c = std::cos(yaw), s = std::sin(yaw);
  sum_forward_ += c * b.velocity_mps.x() + s * b.velocity_mps.y();
  sum_lateral_ += -s * b.velocity_mps.x() + c * b.velocity_mps.y();
  sum_yaw_rate_ += b.omega_radps.z();
  ++n_;
  const double h = b.position_m.z() - ground_z_m_;
  max_height_error_ = std::max(max_height_error_, std::abs(h - height_m_));
  min_height_ = std::min(min_height_, h);
  max_roll_ = std::max(max_roll_, std::abs(b.rpy_rad.x()));
  max_pitch_ = std::max(max_pitch_, std::abs(b.rpy_rad.y()));
  if (h < 0.5 * height_m_ || std::abs(b.rpy_rad.x()) > 1.0 || std::abs(b.rpy_rad.y()) > 1.0 || !std::isfinite(h))
    fell_ = true;
}

}  // namespace locoman
