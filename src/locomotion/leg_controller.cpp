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
                                       const Vec3& v_ref_world, const Vec3& omega_ref_world,
                                       const Vec3& f_world_n) const {
  const Mat3 J = model_.footJacobian(leg, q);
  const Mat3 Rt = base.R.transpose();
  Vec3 F = Rt * (-f_world_n);
  if (!config_.stance_kd_nspm.isZero()) {
    const Vec3 r_world = base.R * model_.footPositionInBody(leg, q);
    const Vec3 v_des = Rt * (-(v_ref_world + omega_ref_world.cross(r_world)));
    F += config_.stance_kd_nspm.cwiseProduct(v_des - J * qd);
  }
  Vec3 tau = J.transpose() * F;
  if (config_.gravity_compensation) tau += gravityTorque(leg, q, base.R);
  return tau;
}

void LegController::legPoint(int leg, const Vec3& q, double a2, double a3, Vec3& p, Mat3& J) const {
  const double l1 = legSideSign(leg) * model_.config().legs.hip_link_m;
  const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
  const double s2 = std::sin(q[1]), c2 = std::cos(q[1]);
  const double s23 = std::sin(q[1] + q[2]), c23 = std::cos(q[1] + q[2]);
  const double h = a2 * c2 + a3 * c23;
  const double dh2 = -a2 * s2 - a3 * s23, dh3 = -a3 * s23;
  p = Vec3(-a2 * s2 - a3 * s23, l1 * c1 + h * s1, l1 * s1 - h * c1);
  J << 0.0, -a2 * c2 - a3 * c23, -a3 * c23,  //
      -l1 * s1 + h * c1, dh2 * s1, dh3 * s1,  //
      l1 * c1 + h * s1, -dh2 * c1, -dh3 * c1;
}

Vec3 LegController::gravityTorque(int leg, const Vec3& q, const Mat3& R) const {
  const LegConfig& l = model_.config().legs;
  // Gravity in the body frame; holding a mass m needs tau = -J^T (m g_body).
  const Vec3 g_body = R.transpose() * Vec3(0.0, 0.0, -model_.gravity());
  Vec3 tau = Vec3::Zero();
  Vec3 p;
  Mat3 J;
  legPoint(leg, q, 0.5 * l.thigh_length_m, 0.0, p, J);
  tau -= l.thigh.mass_kg * (J.transpose() * g_body);
  legPoint(leg, q, l.thigh_length_m, 0.5 * l.calf_length_m, p, J);
  tau -= l.calf.mass_kg * (J.transpose() * g_body);
  legPoint(leg, q, l.thigh_length_m, l.calf_length_m, p, J);
  tau -= l.foot_mass_kg * (J.transpose() * g_body);
  return tau;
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
  if (config_.swing_feedforward_mass_kg > 0.0) F += config_.swing_feedforward_mass_kg * (Rt * ref.acceleration_mps2);
  Vec3 tau = J.transpose() * F;
  if (config_.gravity_compensation) tau += gravityTorque(leg, q, base.R);
  return tau;
}

Vec3 LegController::centerOfMassInBody(const LegJointArray& q_rad, double arm_q_rad) const {
  const RobotConfig& c = model_.config();
  const LegConfig& l = c.legs;
  Vec3 moment = Vec3::Zero();  // sum m_i r_i; the trunk's own term is zero
  Vec3 p;
  Mat3 J;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(q_rad[leg * 3], q_rad[leg * 3 + 1], q_rad[leg * 3 + 2]);
    const Vec3 hip = model_.hipOffset(leg);
    moment += l.hip.mass_kg * hip;
    legPoint(leg, q, 0.5 * l.thigh_length_m, 0.0, p, J);
    moment += l.thigh.mass_kg * (hip + p);
    legPoint(leg, q, l.thigh_length_m, 0.5 * l.calf_length_m, p, J);
    moment += l.calf.mass_kg * (hip + p);
    moment += l.foot_mass_kg * model_.footPositionInBody(leg, q);
  }
  const double L = c.arm.link_length_m;
  moment += c.arm.link_mass_kg *
            (c.arm.mount_m + Vec3(0.5 * L * std::cos(arm_q_rad), 0.0, -0.5 * L * std::sin(arm_q_rad)));
  return moment / model_.totalMass();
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
