#include "locoman/model/robot_model.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/core/rotation.hpp"

namespace locoman {

RobotModel::RobotModel(const RobotConfig& config) : config_(config) {
  const LegConfig& l = config_.legs;
  const double leg_mass = l.hip.mass_kg + l.thigh.mass_kg + l.calf.mass_kg + l.foot_mass_kg;
  total_mass_kg_ = config_.trunk_mass_kg + kNumLegs * leg_mass + config_.arm.link_mass_kg;
  // SRB inertia: trunk plus the leg masses lumped at the hips (the legs' own
  // rotational inertia is small against this).
  body_inertia_ = config_.trunk_inertia_kgm2.asDiagonal();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 r = hipOffset(leg) + Vec3(0.0, 0.0, -0.5 * l.thigh_length_m);
    body_inertia_ += leg_mass * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  }
  const Vec3 ra = armMount() + Vec3(0.5 * config_.arm.link_length_m, 0.0, 0.0);
  body_inertia_ += config_.arm.link_mass_kg * (ra.squaredNorm() * Mat3::Identity() - ra * ra.transpose());
}

Vec3 RobotModel::hipOffset(int leg) const {
  const Vec3& o = config_.legs.hip_offset_m;
  return Vec3(legFrontSign(leg) * o.x(), legSideSign(leg) * std::abs(o.y()), o.z());
}

Vec3 RobotModel::footPositionInHip(int leg, const Vec3& q) const {
  const double l1 = legSideSign(leg) * config_.legs.hip_link_m;
  const double l2 = config_.legs.thigh_length_m, l3 = config_.legs.calf_length_m;
  const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
  const double s2 = std::sin(q[1]), c2 = std::cos(q[1]);
  const double s23 = std::sin(q[1] + q[2]), c23 = std::cos(q[1] + q[2]);
  const double h = l2 * c2 + l3 * c23;  // leg length below the thigh joint, in the leg plane
  return Vec3(-l2 * s2 - l3 * s23, l1 * c1 + h * s1, l1 * s1 - h * c1);
}

Vec3 RobotModel::footPositionInBody(int leg, const Vec3& q) const {
  return hipOffset(leg) + footPositionInHip(leg, q);
}

std::array<Vec3, 4> RobotModel::legChainInBody(int leg, const Vec3& q) const {
  const double l1 = legSideSign(leg) * config_.legs.hip_link_m;
  const double l2 = config_.legs.thigh_length_m;
  const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
  const double s2 = std::sin(q[1]), c2 = std::cos(q[1]);
  const Vec3 hip = hipOffset(leg);
  // Same chain as footPositionInHip with the calf length set to zero for the knee.
  const Vec3 thigh_joint = hip + Vec3(0.0, l1 * c1, l1 * s1);
  const Vec3 knee = hip + Vec3(-l2 * s2, l1 * c1 + l2 * c2 * s1, l1 * s1 - l2 * c2 * c1);
  return {hip, thigh_joint, knee, footPositionInBody(leg, q)};
}

Mat3 RobotModel::footJacobian(int leg, const Vec3& q) const {
  const double l1 = legSideSign(leg) * config_.legs.hip_link_m;
  const double l2 = config_.legs.thigh_length_m, l3 = config_.legs.calf_length_m;
  const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
  const double s2 = std::sin(q[1]), c2 = std::cos(q[1]);
  const double s23 = std::sin(q[1] + q[2]), c23 = std::cos(q[1] + q[2]);
  const double h = l2 * c2 + l3 * c23;
  const double dh2 = -l2 * s2 - l3 * s23, dh3 = -l3 * s23;
  Mat3 J;
  J(0, 0) = 0.0;
  J(0, 1) = -l2 * c2 - l3 * c23;
  J(0, 2) = -l3 * c23;
  J(1, 0) = -l1 * s1 + h * c1;
  J(1, 1) = dh2 * s1;
  J(1, 2) = dh3 * s1;
  J(2, 0) = l1 * c1 + h * s1;
  J(2, 1) = -dh2 * c1;
  J(2, 2) = -dh3 * c1;
  return J;
}

bool RobotModel::inverseKinematics(int leg, const Vec3& p, Vec3& q) const {
  const double l1 = legSideSign(leg) * config_.legs.hip_link_m;
  const double l2 = config_.legs.thigh_length_m, l3 = config_.legs.calf_length_m;
  bool reachable = true;
  // Hip: py + i pz = (l1 - i h) e^{i q1}, with h > 0 the in-plane length.
  const double r2 = p.y() * p.y() + p.z() * p.z();
  double h2 = r2 - l1 * l1;
  if (h2 < 1e-12) {
    h2 = 1e-12;
    reachable = false;
  }
  const double h = std::sqrt(h2);
  q[0] = wrapAngle(std::atan2(p.z(), p.y()) - std::atan2(-h, l1));
  // Knee from the law of cosines in the leg plane (x, h).
  const double d2 = p.x() * p.x() + h * h;
  double c3 = (d2 - l2 * l2 - l3 * l3) / (2.0 * l2 * l3);
  if (c3 > 1.0 || c3 < -1.0) {
    reachable = false;
    c3 = std::max(-1.0, std::min(1.0, c3));
  }
  q[2] = -std::acos(c3);
  // Thigh: h + i(-x) = e^{i q2} (l2 + l3 e^{i q3}).
  q[1] = wrapAngle(std::atan2(-p.x(), h) - std::atan2(l3 * std::sin(q[2]), l2 + l3 * std::cos(q[2])));
  // The thigh range is wider than 2 pi minus a gap: pick the representative inside it.
  if (q[1] < config_.legs.thigh.joint_min_rad && q[1] + 2.0 * M_PI <= config_.legs.thigh.joint_max_rad)
    q[1] += 2.0 * M_PI;
  return reachable;
}

bool RobotModel::standJoints(int leg, double height_m, double stance_width_extra_m, Vec3& q) const {
  const double foot_r = config_.legs.foot_radius_m;
  // Foot centre straight under the thigh joint, one foot radius above the ground.
  const Vec3 foot_in_hip(0.0, legSideSign(leg) * (config_.legs.hip_link_m + stance_width_extra_m),
                         -(height_m - foot_r) - hipOffset(leg).z());
  if (!inverseKinematics(leg, foot_in_hip, q)) return false;
  const Vec3 lo = jointMin(), hi = jointMax();
  for (int j = 0; j < kJointsPerLeg; ++j)
    if (!(q[j] >= lo[j] && q[j] <= hi[j])) return false;
  return true;
}

RobotModel::HeightRange RobotModel::standHeightRange(double stance_width_extra_m) const {
  HeightRange r{1.0, 0.0};
  Vec3 q;
  for (int mm = 1; mm <= 2000; ++mm) {
    const double h = mm * 1e-3;
    bool all = true;
    for (int leg = 0; leg < kNumLegs && all; ++leg) all = standJoints(leg, h, stance_width_extra_m, q);
    if (!all) continue;
    r.min_m = std::min(r.min_m, h);
    r.max_m = std::max(r.max_m, h);
  }
  return r;
}

std::array<Vec3, kNumLegs> RobotModel::hipPositionsWorld(const BasePose& pose) const {
  const Mat3 R = rotationFromEuler(pose.rpy_rad);
  std::array<Vec3, kNumLegs> out;
  for (int leg = 0; leg < kNumLegs; ++leg) out[leg] = pose.position_m + R * hipOffset(leg);
  return out;
}

Vec3 RobotModel::jointMin() const {
  const LegConfig& l = config_.legs;
  return Vec3(l.hip.joint_min_rad, l.thigh.joint_min_rad, l.calf.joint_min_rad);
}

Vec3 RobotModel::jointMax() const {
  const LegConfig& l = config_.legs;
  return Vec3(l.hip.joint_max_rad, l.thigh.joint_max_rad, l.calf.joint_max_rad);
}

Vec3 RobotModel::jointTorqueLimit() const {
  const LegConfig& l = config_.legs;
  return Vec3(l.hip.torque_limit_nm, l.thigh.torque_limit_nm, l.calf.torque_limit_nm);
}

Vec3 RobotModel::gripperPositionInBody(double q_arm) const {
  const double L = config_.arm.link_length_m;
  return armMount() + Vec3(L * std::cos(q_arm), 0.0, -L * std::sin(q_arm));
}

Vec3 RobotModel::armJacobianInBody(double q_arm) const {
  const double L = config_.arm.link_length_m;
  return Vec3(-L * std::sin(q_arm), 0.0, -L * std::cos(q_arm));
}

Vec3 RobotModel::gripperPositionWorld(const BasePose& pose, double q_arm) const {
  return pose.position_m + rotationFromEuler(pose.rpy_rad) * gripperPositionInBody(q_arm);
}

Vec3 RobotModel::armJacobianWorld(const BasePose& pose, double q_arm) const {
  return rotationFromEuler(pose.rpy_rad) * armJacobianInBody(q_arm);
}

Vec3 RobotModel::armHingeWorld(const BasePose& pose) const {
  return pose.position_m + rotationFromEuler(pose.rpy_rad) * armMount();
}

Vec3 RobotModel::armAxisWorld(const BasePose& pose) const {
  return rotationFromEuler(pose.rpy_rad) * Vec3(0.0, 1.0, 0.0);
}

double RobotModel::armAngleToward(const BasePose& pose, const Vec3& point_world) const {
  const Vec3 d = rotationFromEuler(pose.rpy_rad).transpose() * (point_world - armHingeWorld(pose));
  // gripper = mount + L [cos q, 0, -sin q] (body frame)
  const double q = std::atan2(-d.z(), d.x());
  return std::clamp(q, config_.arm.joint_min_rad, config_.arm.joint_max_rad);
}

double RobotModel::armTorqueForForceAt(const BasePose& pose, const Vec3& point_world,
                                       const Vec3& force_world_n) const {
  return armAxisWorld(pose).dot((point_world - armHingeWorld(pose)).cross(force_world_n));
}

}  // namespace locoman
