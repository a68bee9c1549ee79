#include "locoman/estimation/invariant_ekf.hpp"

#include <cmath>

#include "locoman/core/rotation.hpp"

namespace locoman {
namespace {

constexpr int kR = 0, kV = 3, kP = 6, kBg = 21, kBa = 24;
constexpr int contactIndex(int leg) { return 9 + 3 * leg; }
using Cov = InvariantEkfCovariance;
using ErrVec = Eigen::Matrix<double, kInvariantEkfDim, 1>;

// SO(3) exponential (Rodrigues).
Mat3 expSo3(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 K = skew(phi);
  if (theta < 1e-8) return Mat3::Identity() + K + 0.5 * K * K;
  return Mat3::Identity() + (std::sin(theta) / theta) * K + ((1.0 - std::cos(theta)) / (theta * theta)) * K * K;
}

// Left Jacobian of SO(3): the J in exp of SE_K(3), v' = exp(phi) v + J(phi) delta_v.
Mat3 leftJacobianSo3(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 K = skew(phi);
  if (theta < 1e-8) return Mat3::Identity() + 0.5 * K + (1.0 / 6.0) * K * K;
  const double t2 = theta * theta;
  return Mat3::Identity() + ((1.0 - std::cos(theta)) / t2) * K + ((theta - std::sin(theta)) / (t2 * theta)) * K * K;
}

Mat3 orthonormal(const Mat3& R) { return Quat(R).normalized().toRotationMatrix(); }

}  // namespace

void visit(FieldVisitor& v, InvariantEkfState& s) {
  visitMatrix(v, "rotation", s.rotation);
  visitVec3(v, "velocity_mps", s.velocity_mps);
  visitVec3(v, "position_m", s.position_m);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    v.beginGroup(FieldName{"contact_m", leg});
    visitVec3(v, "d", s.contact_m[leg]);
    v.endGroup();
  }
  visitVec3(v, "gyro_bias_radps", s.gyro_bias_radps);
  visitVec3(v, "accel_bias_mps2", s.accel_bias_mps2);
  visitVec3(v, "omega_body_radps", s.omega_body_radps);
  visitMatrix(v, "P", s.P);
}

InvariantEkf::InvariantEkf(const EstimationConfig& config, double gravity_mps2, double stance_foot_z_m)
    : config_(config.invariant_ekf),
      legs_(config.legs),
      gate_chi2_(config.health.gate_chi2),
      foot_velocity_sigma_mps_(config.health.foot_velocity_sigma_mps),
      gravity_mps2_(gravity_mps2),
      stance_foot_z_m_(stance_foot_z_m) {}

Mat3 InvariantEkf::kinematicsNoise(const InvariantEkfState& s, int leg, const FilterStepInput& in) const {
  const Mat3& J = in.legs.jacobian[leg];
  const double se = config_.encoder_sigma_rad * config_.encoder_sigma_rad;
  const double sk = config_.kinematics_sigma_m * config_.kinematics_sigma_m;
  const Mat3 body = sk * Mat3::Identity() + se * J * J.transpose();
  return s.rotation * body * s.rotation.transpose();
}

void InvariantEkf::augment(InvariantEkfState& s, int leg, const FilterStepInput& in) const {
  const int d = contactIndex(leg);
  s.contact_m[leg] = s.position_m + s.rotation * in.legs.foot_body_m[leg];
  s.P.middleRows<3>(d) = s.P.middleRows<3>(kP);
  s.P.middleCols<3>(d) = s.P.middleCols<3>(kP);
  s.P.block<3, 3>(d, d) = s.P.block<3, 3>(kP, kP) + kinematicsNoise(s, leg, in);
}

void InvariantEkf::reset(InvariantEkfState& s, const FilterStepInput& in, const Vec3& position_m) const {
  s = InvariantEkfState{};
  s.rotation = orthonormal(in.imu_rotation);
  s.position_m = position_m;
  s.omega_body_radps = in.imu_usable ? in.gyro_radps : Vec3::Zero();
  const auto sq = [](double x) { return x * x; };
  s.P.setZero();
  s.P.diagonal().segment<2>(kR).setConstant(sq(config_.initial_attitude_sigma_rad));
  s.P(kR + 2, kR + 2) = sq(config_.initial_yaw_sigma_rad);
  s.P.diagonal().segment<3>(kV).setConstant(sq(config_.initial_velocity_sigma_mps));
  s.P.diagonal().segment<3>(kP).setConstant(sq(config_.initial_position_sigma_m));
  s.P.diagonal().segment<3>(kBg).setConstant(sq(config_.initial_gyro_bias_sigma_radps));
  s.P.diagonal().segment<3>(kBa).setConstant(sq(config_.initial_accel_bias_sigma_mps2));
  for (int leg = 0; leg < kNumLegs; ++leg) augment(s, leg, in);
}

void InvariantEkf::propagate(InvariantEkfState& s, const FilterStepInput& in) const {
  const double dt = in.dt_s;
  const Mat3 R = s.rotation;
  const Vec3 v = s.velocity_mps;
  const Vec3 p = s.position_m;
  const Vec3 g(0.0, 0.0, -gravity_mps2_);
  const bool imu = in.imu_usable;
  // Without the IMU: hold the attitude and assume no acceleration, with inflated noise.
  const Vec3 w = imu ? Vec3(in.gyro_radps - s.gyro_bias_radps) : Vec3::Zero();
  const Vec3 a = imu ? Vec3(in.accel_mps2 - s.accel_bias_mps2) : Vec3(-(R.transpose() * g));
  if (imu) s.omega_body_radps = w;
  const Vec3 a_world = R * a + g;

  // Error dynamics xi' = A xi (paper, eq. of the right-invariant error with biases):
  //   xi_R' = -R zeta_g,  xi_v' = g^ xi_R - v^ R zeta_g - R zeta_a,
  //   xi_p' = xi_v - p^ R zeta_g,  xi_d' = -d^ R zeta_g.
  // The bias columns drop out while the IMU is not used.
  const Mat3 gx = skew(g);
  const Mat3 vxR = skew(v) * R;
  const Mat3 pxR = skew(p) * R;
  std::array<Mat3, kNumLegs> dxR;
  for (int leg = 0; leg < kNumLegs; ++leg) dxR[leg] = skew(s.contact_m[leg]) * R;
  const auto applyA = [&](const Cov& X) {
    Cov out = Cov::Zero();
    out.middleRows<3>(kV) = gx * X.middleRows<3>(kR);
    out.middleRows<3>(kP) = X.middleRows<3>(kV);
    if (imu) {
      out.middleRows<3>(kR) = -R * X.middleRows<3>(kBg);
      out.middleRows<3>(kV) -= vxR * X.middleRows<3>(kBg) + R * X.middleRows<3>(kBa);
      out.middleRows<3>(kP) -= pxR * X.middleRows<3>(kBg);
      for (int leg = 0; leg < kNumLegs; ++leg)
        out.middleRows<3>(contactIndex(leg)) = -dxR[leg] * X.middleRows<3>(kBg);
    }
    return out;
  };
  // P <- Phi P Phi^T with Phi = I + A dt, to first order in dt: P + dt (A P + P A^T).
  const Cov M = applyA(s.P);
  s.P.noalias() += dt * M;
  s.P.noalias() += dt * M.transpose();

  // Process noise Ad_X Qc Ad_X^T dt (noise in the body frame: gyro, accel,
  // contact drift). Ad_X's columns for the accelerometer and the contacts are
  // R on the diagonal (R R^T = I); the gyro's are G = [R; v^R; p^R; d_i^R].
  Eigen::Matrix<double, 21, 3> G;
  G.middleRows<3>(kR) = R;
  G.middleRows<3>(kV) = vxR;
  G.middleRows<3>(kP) = pxR;
  for (int leg = 0; leg < kNumLegs; ++leg) G.middleRows<3>(contactIndex(leg)) = dxR[leg];
  const double imu_scale = imu ? 1.0 : 1.0 + legs_.untrusted_noise_factor;
  const double q_g = config_.gyro_noise_radps * config_.gyro_noise_radps * imu_scale;
  s.P.topLeftCorner<21, 21>().noalias() += (dt * q_g) * G * G.transpose();
  s.P.diagonal().segment<3>(kV).array() += dt * config_.accel_noise_mps2 * config_.accel_noise_mps2 * imu_scale;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double trust = in.contact.contact[leg] ? in.contact.trust[leg] : 0.0;
    const double scale = 1.0 + (1.0 - trust) * legs_.untrusted_noise_factor;
    s.P.diagonal().segment<3>(contactIndex(leg)).array() +=
        dt * config_.contact_velocity_sigma_mps * config_.contact_velocity_sigma_mps * scale;
  }
  s.P.diagonal().segment<3>(kBg).array() += dt * config_.gyro_bias_walk_radps * config_.gyro_bias_walk_radps;
  s.P.diagonal().segment<3>(kBa).array() += dt * config_.accel_bias_walk_mps2 * config_.accel_bias_walk_mps2;

  // The mean (zero-order hold of the IMU over the step).
  s.position_m = p + dt * v + 0.5 * dt * dt * a_world;
  s.velocity_mps = v + dt * a_world;
  s.rotation = orthonormal(R * expSo3(w * dt));
  // A rolling stance foot's centre moves (filter_step.hpp); a known input to d_i.
  for (int leg = 0; leg < kNumLegs; ++leg)
    if (in.contact.contact[leg]) s.contact_m[leg] += dt * rollingVelocity(R, in.legs, leg);
}

void InvariantEkf::retract(InvariantEkfState& s, const ErrVec& delta) {
  const Vec3 phi = delta.segment<3>(kR);
  const Mat3 E = expSo3(phi);
  const Mat3 J = leftJacobianSo3(phi);
  s.rotation = orthonormal(E * s.rotation);
  s.velocity_mps = E * s.velocity_mps + J * delta.segment<3>(kV);
  s.position_m = E * s.position_m + J * delta.segment<3>(kP);
  for (int leg = 0; leg < kNumLegs; ++leg)
    s.contact_m[leg] = E * s.contact_m[leg] + J * delta.segment<3>(contactIndex(leg));
  s.gyro_bias_radps += delta.segment<3>(kBg);
  s.accel_bias_mps2 += delta.segment<3>(kBa);
}

void InvariantEkf::update(InvariantEkfState& s, const FilterStepInput& in, LegGate& gate) const {
  propagate(s, in);
  // A foot out of contact follows the kinematics; one that just touched down
  // starts its contact point there (measured from the next tick on).
  for (int leg = 0; leg < kNumLegs; ++leg)
    if (!in.contact.contact[leg] || in.contact.touchdown[leg]) augment(s, leg, in);
  // Innovation gate on the prior: the kinematics residual R fk - (d - p) and
  // the foot's ground velocity (a slipping foot moves).
  const double r_gv = foot_velocity_sigma_mps_ * foot_velocity_sigma_mps_;
  std::array<double, kNumLegs> m{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!in.contact.contact[leg] || in.contact.touchdown[leg]) continue;
    const int d = contactIndex(leg);
    const Vec3 z = s.rotation * in.legs.foot_body_m[leg] - (s.contact_m[leg] - s.position_m);
    const Mat3 S = s.P.block<3, 3>(d, d) + s.P.block<3, 3>(kP, kP) - s.P.block<3, 3>(d, kP) -
                   s.P.block<3, 3>(kP, d) + kinematicsNoise(s, leg, in);
    const Vec3 e_v = footGroundVelocity(s.velocity_mps, s.rotation, s.omega_body_radps, in.legs, leg);
    const Mat3 S_v = s.P.block<3, 3>(kV, kV) + r_gv * Mat3::Identity();
    m[leg] = std::max(z.dot(S.ldlt().solve(z)), e_v.dot(S_v.ldlt().solve(e_v)));
  }
  decideGate(gate, in.contact, m, gate_chi2_);
  std::array<bool, kNumLegs> used{};
  // Forward kinematics of each stance foot, one leg at a time (3-D updates):
  // residual R fk - (d - p) = -(xi_d - xi_p) + noise; H = [0 0 -I .. I ..].
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!in.contact.contact[leg] || in.contact.touchdown[leg]) continue;
    if (gate.rejected[leg]) {
      // A slipping foot (or a wrong contact decision): its contact point starts afresh.
      augment(s, leg, in);
      continue;
    }
    const int d = contactIndex(leg);
    const Vec3 z = s.rotation * in.legs.foot_body_m[leg] - (s.contact_m[leg] - s.position_m);
    const Mat3 N = kinematicsNoise(s, leg, in);
    const Mat3 HPHt = s.P.block<3, 3>(d, d) + s.P.block<3, 3>(kP, kP) - s.P.block<3, 3>(d, kP) - s.P.block<3, 3>(kP, d);
    const double scale = 1.0 + (1.0 - in.contact.trust[leg]) * legs_.untrusted_noise_factor;
    const Mat3 S = HPHt + scale * N;
    const Eigen::Matrix<double, kInvariantEkfDim, 3> PHt = s.P.middleCols<3>(d) - s.P.middleCols<3>(kP);
    const Eigen::Matrix<double, kInvariantEkfDim, 3> K = S.ldlt().solve(PHt.transpose()).transpose();
    retract(s, K * z);
    s.P.noalias() -= K * PHt.transpose();
    used[leg] = true;
  }
  if (config_.foot_height_measurement) footHeightUpdate(s, in, used);
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
}

void InvariantEkf::footHeightUpdate(InvariantEkfState& s, const FilterStepInput& in,
                                    const std::array<bool, kNumLegs>& used) const {
  // Flat ground: a stance contact point's height is the ground's. Residual
  // d_z_hat - h = [d_y, -d_x, 0] xi_R + xi_d_z (d_hat = exp(xi_R) d + xi_d).
  const double r_z = config_.foot_height_sigma_m * config_.foot_height_sigma_m;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!used[leg]) continue;
    const int d = contactIndex(leg);
    const Vec3& c = s.contact_m[leg];
    // H = c_y e_0 - c_x e_1 + e_(d+2): three columns of P.
    const ErrVec PHt = c.y() * s.P.col(kR) - c.x() * s.P.col(kR + 1) + s.P.col(d + 2);
    const double scale = 1.0 + (1.0 - in.contact.trust[leg]) * legs_.untrusted_noise_factor;
    const double S = c.y() * PHt(kR) - c.x() * PHt(kR + 1) + PHt(d + 2) + scale * r_z;
    const ErrVec K = PHt / S;
    retract(s, K * (stance_foot_z_m_ - c.z()));
    s.P.noalias() -= K * PHt.transpose();
  }
}

FilterEstimate InvariantEkf::estimate(const InvariantEkfState& s) const {
  FilterEstimate e;
  e.rotation = s.rotation;
  e.position_m = s.position_m;
  e.velocity_mps = s.velocity_mps;
  e.omega_world_radps = s.rotation * s.omega_body_radps;
  // The world-frame errors: p_hat - p = xi_p - p_hat^ xi_R (likewise v), so
  // cov = T P T^T with T = [-p_hat^, I] on (xi_R, xi_p).
  const auto sigma = [&](int block, const Vec3& x) {
    const Mat3 X = skew(x);
    const Mat3 C = s.P.block<3, 3>(block, block) - X * s.P.block<3, 3>(kR, block) -
                   s.P.block<3, 3>(block, kR) * X.transpose() + X * s.P.block<3, 3>(kR, kR) * X.transpose();
    return Vec3(C.diagonal().cwiseMax(0.0).cwiseSqrt());
  };
  e.position_sigma_m = sigma(kP, s.position_m);
  e.velocity_sigma_mps = sigma(kV, s.velocity_mps);
  e.attitude_sigma_rad = s.P.diagonal().segment<3>(kR).cwiseMax(0.0).cwiseSqrt();
  e.gyro_bias_radps = s.gyro_bias_radps;
  e.accel_bias_mps2 = s.accel_bias_mps2;
  return e;
}

}  // namespace locoman
