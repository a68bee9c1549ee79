#include "locoman/locomotion/leg_controller.hpp"

#include <algorithm>
#include <cmath>

namespace locoman {

LegController::LegController(const RobotModel& model, const LegControlConfig& config)
    : model_(model), config_(config), torque_limit_(model.jointTorqueLimit()) {}

Vec3 LegController::shoulderInBody(int leg) const {
  return model_.hipOffset(leg) + Vec3(0.0, legSideSign(leg) * model_.config().legs.hip_link_m, 0.0);
}

Vec3 LegController::stanceTorque(int leg, const Vec3& q, const Mat3& R, const Vec3& f_world_n) const {
  const Mat3 J = model_.footJacobian(leg, q);
  return J.transpose() * (R.transpose() * (-f_world_n));
}

Vec3 LegController::stanceTorqueDamped(int leg, const Vec3& q, const Vec3& qd, const BaseKinematics& base,
                                       const Vec3& f_world_n) const {
  const Mat3 J = model_.footJacobian(leg, q);
  Vec3 F = base.R.transpose() * (-f_world_n);
  if (!config_.stance_kd_nspm.isZero()) {
    const Vec3 v_world = footVelocityWorld(leg, q, qd, base);
    F -= config_.stance_kd_nspm.cwiseProduct(base.R.transpose() * v_world);
  }
  return J.transpose() * F;
}

Vec3 LegController::footPositionWorld(int leg, const Vec3& q, const BaseKinematics& base) const {
  return base.position_m + base.R * model_.footPositionInBody(leg, q);
}

Vec3 LegController::footVelocityWorld(int leg, const Vec3& q, const Vec3& qd, const BaseKinematics& base) const {
  const Vec3 r_world = base.R * model_.footPositionInBody(leg, q);
  return base.velocity_mps + base.omega_radps.cross(r_world) + base.R * (model_.footJacobian(leg, q) * qd);
}

Vec3 LegController::swingTorque(int leg, const Vec3& q, const Vec3& qd, const BaseKinematics& base,
                                const FootReference& ref) const {
  const Mat3 Rt = base.R.transpose();
  const Mat3 J = model_.footJacobian(leg, q);
  const Vec3 p_body = model_.footPositionInBody(leg, q);
  const Vec3 v_body = J * qd;
  // Reference relative to the moving body: p_b = R^T (p - p_base), v_b = R^T (v - v_base - omega x (p - p_base)).
  const Vec3 r_world = ref.position_m - base.position_m;
  const Vec3 p_des = Rt * r_world;
  const Vec3 v_des = Rt * (ref.velocity_mps - base.velocity_mps - base.omega_radps.cross(r_world));
  Vec3 F = config_.swing_kp_npm.cwiseProduct(p_des - p_body) + config_.swing_kd_nspm.cwiseProduct(v_des - v_body);
  if (config_.swing_feedforward_mass_kg > 0.0) {
    const Vec3 g_world(0.0, 0.0, -model_.gravity());
    F += config_.swing_feedforward_mass_kg * (Rt * (ref.acceleration_mps2 - g_world));
  }
  return J.transpose() * F;
}

bool LegController::clampTorque(Vec3& tau) const {
  bool clamped = false;
  for (int i = 0; i < 3; ++i) {
    const double lim = torque_limit_[i];
    // A non-finite torque (bad input upstream) becomes zero rather than a saturated push.
    const double t = std::isfinite(tau[i]) ? std::min(lim, std::max(-lim, tau[i])) : 0.0;
    if (t != tau[i]) clamped = true;
    tau[i] = t;
  }
  return clamped;
}

}  // namespace locoman
