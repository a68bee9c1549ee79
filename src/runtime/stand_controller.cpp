#include "locoman/runtime/stand_controller.hpp"

#include <cmath>
#include <cstdio>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"

namespace locoman {

namespace {

StandConfig parseStand(const ConfigNode& root) {
  StandConfig c;
  c.tick_rate_hz = root.getFixed("tick_rate_hz", kTickRateHz, kTickWhy);
  const ConfigNode crouch = root.child("crouch");
  c.crouch_joint_rad = crouch.getVec3("joint_rad", -4.0, 4.0);
  c.crouch_where = crouch.where("joint_rad");
  c.settle_time_s = crouch.getDouble("settle_time_s", 0.0, 60.0);
  const ConfigNode stand = root.child("stand");
  c.height_m = stand.getDouble("height_m", 0.1, 1.0);
  c.height_where = stand.where("height_m");
  c.stance_width_extra_m = stand.getDouble("stance_width_extra_m", -0.1, 0.2);
  c.stand_up_time_s = stand.getDouble("stand_up_time_s", 0.01, 60.0);
  c.kp_nm_per_rad = stand.getVec3("kp_nm_per_rad", 0.0, 2000.0);
  c.kd_nms_per_rad = stand.getVec3("kd_nms_per_rad", 0.0, 200.0);
  c.gravity_feedforward = stand.getBool("gravity_feedforward");
  const ConfigNode arm = root.child("arm");
  c.arm_q_rad = arm.getDouble("q_rad", -3.2, 3.2);
  c.arm_kp_nm_per_rad = arm.getDouble("kp_nm_per_rad", 0.0, 500.0);
  c.arm_kd_nms_per_rad = arm.getDouble("kd_nms_per_rad", 0.0, 5.0);
  root.finish();
  return c;
}

}  // namespace

StandConfig loadStandConfig(const std::string& path) { return parseStand(ConfigNode::loadFile(path)); }

StandConfig loadStandConfigFromString(const std::string& text, const std::string& source_name) {
  return parseStand(ConfigNode::loadString(text, source_name));
}

void checkCrouchWithinLimits(const StandConfig& config, const RobotModel& model) {
  static const char* kJoint[] = {"hip", "thigh", "calf"};
  static const char* kLeg[] = {"FR", "FL", "RR", "RL"};
  const Vec3 lo = model.jointMin(), hi = model.jointMax();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q = crouchJoints(config, leg);
    for (int j = 0; j < kJointsPerLeg; ++j)
      if (!(q[j] >= lo[j] && q[j] <= hi[j])) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%s angle %.4g rad (leg %s) is outside the robot's joint limits [%.4g, %.4g] rad",
                      kJoint[j], q[j], kLeg[leg], lo[j], hi[j]);
        throw Error((config.crouch_where.empty() ? std::string("stand: crouch.joint_rad: ") : config.crouch_where) + buf);
      }
  }
}

StandController::StandController(const RobotModel& model, const StandConfig& config,
                                 const ArmDriverConfig& arm_config)
    : model_(model),
      config_(config),
      arm_(model.config().arm.actuator, arm_config),
      estimation_(model, 1.0 / config.tick_rate_hz) {
  checkCrouchWithinLimits(config, model);
  const ArmConfig& a = model.config().arm;
  if (config.arm_q_rad < a.joint_min_rad || config.arm_q_rad > a.joint_max_rad)
    throw Error("stand: arm.q_rad is outside the arm's joint limits");
  settle_ticks_ = static_cast<std::uint64_t>(std::llround(config.settle_time_s * config.tick_rate_hz));
  stand_up_ticks_ = static_cast<std::uint64_t>(std::llround(config.stand_up_time_s * config.tick_rate_hz));
  const double weight_per_leg_n = model.totalMass() * model.gravity() / kNumLegs;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    Vec3 q;
    if (!model.standJoints(leg, config.height_m, config.stance_width_extra_m, q)) {
      const RobotModel::HeightRange r = model.standHeightRange(config.stance_width_extra_m);
      char buf[200];
      std::snprintf(buf, sizeof buf, "%.4g m is out of the legs' reach (the robot stands at %.3f to %.3f m)",
                    config.height_m, r.min_m, r.max_m);
      throw Error((config.height_where.empty() ? std::string("stand: stand.height_m: ") : config.height_where) + buf);
    }
    stand_q_[leg] = q;
    // The leg pushes down on the ground with a quarter of the weight: tau = J^T (-f).
    stand_tau_ff_[leg] = -model.footJacobian(leg, q).transpose() * Vec3(0.0, 0.0, weight_per_leg_n);
  }
}

Vec3 crouchJoints(const StandConfig& config, int leg) {
  Vec3 q = config.crouch_joint_rad;
  q[0] *= -legSideSign(leg);  // configured for the right legs; mirror the hip on the left
  return q;
}

Vec3 StandController::crouchJoints(int leg) const { return locoman::crouchJoints(config_, leg); }

void StandController::step(const CycleInput& in, CycleOutput& out) {
  out.can_tx.clear();
  out.diag.events = 0;
  estimation_.update(in, arm_.joint().valid ? arm_.joint().q_rad : config_.arm_q_rad, nullptr, estimated_,
                     out.diag.estimation);
  // Arm: powered from the first tick, held with a PD plus the link's own weight.
  const ArmConfig& a = model_.config().arm;
  ArmCommand arm_cmd;
  arm_cmd.enable = true;
  arm_cmd.q_des_rad = config_.arm_q_rad;
  arm_cmd.kp_nm_per_rad = config_.arm_kp_nm_per_rad;
  arm_cmd.kd_nms_per_rad = config_.arm_kd_nms_per_rad;
  const double pitch = estimated_.base.rpy_rad.y();
  arm_cmd.tau_ff_nm = -a.link_mass_kg * model_.gravity() * 0.5 * a.link_length_m * std::cos(config_.arm_q_rad + pitch);
  out.diag.events |= arm_.step(in.tick, in.can_rx, arm_cmd, out.can_tx, out.diag.arm);
  const std::uint64_t t = in.tick;
  double s = 0.0;  // 0 = crouch, 1 = standing
  if (t < settle_ticks_) {
    out.phase = kCrouch;
  } else if (t < settle_ticks_ + stand_up_ticks_) {
    out.phase = kStandingUp;
    const double x = static_cast<double>(t - settle_ticks_) / static_cast<double>(stand_up_ticks_);
    s = 0.5 - 0.5 * std::cos(M_PI * x);
  } else {
    out.phase = kHolding;
    s = 1.0;
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q0 = crouchJoints(leg);
    const Vec3 q_des = q0 + s * (stand_q_[leg] - q0);
    for (int j = 0; j < kJointsPerLeg; ++j) {
      JointCommand& c = out.joints[leg * kJointsPerLeg + j];
      c.q_des_rad = q_des[j];
      c.qd_des_radps = 0.0;
      c.kp_nm_per_rad = config_.kp_nm_per_rad[j];
      c.kd_nms_per_rad = config_.kd_nms_per_rad[j];
      c.tau_ff_nm = config_.gravity_feedforward ? s * stand_tau_ff_[leg][j] : 0.0;
    }
  }
}

void StandController::visitState(FieldVisitor& v) {
  v.beginGroup({"arm"});
  arm_.visitState(v);
  v.endGroup();
  estimation_.visitState(v);
}

}  // namespace locoman
