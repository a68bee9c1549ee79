#include "locoman/estimation/linear_kf.hpp"

#include <cmath>

namespace locoman {
namespace {

constexpr int kN = 18;  // state: p (0), v (3), foot i (6 + 3 i)
constexpr int kM = 28;  // measurements: leg position (3 i), leg velocity (12 + 3 i), foot height (24 + i)
using StateVec = Eigen::Matrix<double, kN, 1>;

constexpr int foot(int leg) { return 6 + 3 * leg; }

}  // namespace

void visit(FieldVisitor& v, LinearKfState& s) {
  visitMatrix(v, "x", s.x);
  visitMatrix(v, "P", s.P);
  visitMatrix(v, "rotation", s.rotation);
  visitVec3(v, "omega_body_radps", s.omega_body_radps);
}

LinearKf::LinearKf(const EstimationConfig& config, double gravity_mps2, double stance_foot_z_m)
    : config_(config.linear_kf),
      legs_(config.legs),
      gate_chi2_(config.health.gate_chi2),
      foot_velocity_sigma_mps_(config.health.foot_velocity_sigma_mps),
      gravity_mps2_(gravity_mps2),
      stance_foot_z_m_(stance_foot_z_m) {}

void LinearKf::reset(LinearKfState& s, const FilterStepInput& in, const Vec3& position_m) const {
  s.rotation = in.imu_rotation;
  s.omega_body_radps = in.imu_usable ? in.gyro_radps : Vec3::Zero();
  s.x.setZero();
  s.x.segment<3>(0) = position_m;
  for (int leg = 0; leg < kNumLegs; ++leg)
    s.x.segment<3>(foot(leg)) = position_m + s.rotation * in.legs.foot_body_m[leg];
  s.P.setZero();
  const double sp = config_.initial_position_sigma_m * config_.initial_position_sigma_m;
  s.P.diagonal().setConstant(sp);
  s.P.diagonal().segment<3>(3).setConstant(config_.initial_velocity_sigma_mps * config_.initial_velocity_sigma_mps);
  // The feet start at the trunk position plus kinematics: their errors are the trunk's.
  for (int leg = 0; leg < kNumLegs; ++leg) {
    s.P.block<3, 3>(foot(leg), 0).diagonal().setConstant(sp);
    s.P.block<3, 3>(0, foot(leg)).diagonal().setConstant(sp);
    for (int other = 0; other < kNumLegs; ++other)
      if (other != leg) s.P.block<3, 3>(foot(leg), foot(other)).diagonal().setConstant(sp);
    s.P.block<3, 3>(foot(leg), foot(leg)).diagonal().setConstant(
        sp + config_.leg_position_sigma_m * config_.leg_position_sigma_m);
  }
}

void LinearKf::update(LinearKfState& s, const FilterStepInput& in, LegGate& gate) const {
  const double dt = in.dt_s;
  if (in.imu_usable) {
    s.rotation = in.imu_rotation;
    s.omega_body_radps = in.gyro_radps;
  }
  const Mat3& R = s.rotation;
  const Vec3 g(0.0, 0.0, -gravity_mps2_);
  // Without the IMU the acceleration is unknown: zero, with inflated process noise.
  const Vec3 a_world = in.imu_usable ? Vec3(R * in.accel_mps2 + g) : Vec3::Zero();
  const double k = legs_.untrusted_noise_factor;

  // ---- predict: p += v dt + a dt^2 / 2, v += a dt; P = A P A^T + Q.
  s.x.segment<3>(0) += dt * s.x.segment<3>(3) + 0.5 * dt * dt * a_world;
  s.x.segment<3>(3) += dt * a_world;
  for (int leg = 0; leg < kNumLegs; ++leg)  // a rolling stance foot's centre moves (filter_step.hpp)
    if (in.contact.contact[leg]) s.x.segment<3>(foot(leg)) += dt * rollingVelocity(R, in.legs, leg);
  s.P.topRows<3>() += dt * s.P.middleRows<3>(3);
  s.P.leftCols<3>() += dt * s.P.middleCols<3>(3);
  const double q_p = config_.position_process_sigma_m * config_.position_process_sigma_m * dt;
  const double q_v = config_.accel_sigma_mps2 * config_.accel_sigma_mps2 * dt * (in.imu_usable ? 1.0 : 1.0 + k);
  s.P.diagonal().segment<3>(0).array() += q_p;
  s.P.diagonal().segment<3>(3).array() += q_v;
  const double q_f = config_.foot_process_sigma_m * config_.foot_process_sigma_m * dt;

  // ---- measurements, Cheetah-Software's: each leg's p - p_foot (3), the
  // trunk velocity it implies (3) and the foot height (1), all from the
  // prior. R is diagonal, so they are applied one scalar at a time (the same
  // result as the batch update, without a 28 x 28 factorisation).
  const double r_p = config_.leg_position_sigma_m * config_.leg_position_sigma_m;
  const double r_v = config_.leg_velocity_sigma_mps * config_.leg_velocity_sigma_mps;
  const double r_z = config_.foot_height_sigma_m * config_.foot_height_sigma_m;
  const Vec3 p = s.x.segment<3>(0);
  const Vec3 v = s.x.segment<3>(3);
  // Innovation gate (nominal noise, the prior): the leg's position
  // measurement and its foot's ground velocity (a slipping foot moves).
  const double r_gv = foot_velocity_sigma_mps_ * foot_velocity_sigma_mps_;
  std::array<double, kNumLegs> m{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!in.contact.contact[leg]) continue;
    const int f = foot(leg);
    const Vec3 e_p = -(R * in.legs.foot_body_m[leg]) - (p - s.x.segment<3>(f));
    const Mat3 S_p = s.P.block<3, 3>(0, 0) + s.P.block<3, 3>(f, f) - s.P.block<3, 3>(0, f) - s.P.block<3, 3>(f, 0) +
                     r_p * Mat3::Identity();
    const Vec3 e_v = footGroundVelocity(v, R, s.omega_body_radps, in.legs, leg);
    const Mat3 S_v = s.P.block<3, 3>(3, 3) + r_gv * Mat3::Identity();
    m[leg] = std::max(e_p.dot(S_p.ldlt().solve(e_p)), e_v.dot(S_v.ldlt().solve(e_v)));
  }
  decideGate(gate, in.contact, m, gate_chi2_);

  struct Row {
    int a;
    double ca;
    int b;  // -1: none
    double cb;
    double y;
    double r;
  };
  std::array<Row, kM> rows{};
  int n = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3& fk = in.legs.foot_body_m[leg];
    const Vec3 p_rel = R * fk;
    // Trunk velocity implied by a foot that rolls without slipping: u_roll = v + R (omega x fk + J qd).
    const Vec3 v_leg = rollingVelocity(R, in.legs, leg) -
                       R * (s.omega_body_radps.cross(fk) + in.legs.foot_velocity_body_mps[leg]);
    const int f = foot(leg);
    const double trust = in.contact.contact[leg] && !gate.rejected[leg] ? in.contact.trust[leg] : 0.0;
    const double scale = 1.0 + (1.0 - trust) * k;
    s.P.block<3, 3>(f, f).diagonal().array() += q_f * scale;
    for (int i = 0; i < 3; ++i) rows[n++] = Row{i, 1.0, f + i, -1.0, -p_rel[i], r_p * scale};
    // Cheetah-Software blends a leg of low trust toward the prediction; a leg
    // of no trust (swing, rejected) gives no velocity or height row at all, so
    // that it adds no information (Cheetah's pseudo-measurement of the
    // prediction would shrink the covariance of a robot that touches nothing).
    if (trust <= 0.0) continue;
    for (int i = 0; i < 3; ++i) rows[n++] = Row{3 + i, 1.0, -1, 0.0, trust * v_leg[i] + (1.0 - trust) * v[i], r_v * scale};
    rows[n++] = Row{f + 2, 1.0, -1, 0.0, trust * stance_foot_z_m_ + (1.0 - trust) * (p.z() + p_rel.z()), r_z * scale};
  }

  // ---- update, one row at a time: h = ca e_a + cb e_b.
  for (int i = 0; i < n; ++i) {
    const Row& w = rows[i];
    StateVec PHt = w.ca * s.P.col(w.a);
    double hx = w.ca * s.x(w.a);
    if (w.b >= 0) {
      PHt += w.cb * s.P.col(w.b);
      hx += w.cb * s.x(w.b);
    }
    const double S = w.ca * PHt(w.a) + (w.b >= 0 ? w.cb * PHt(w.b) : 0.0) + w.r;
    const StateVec K = PHt / S;
    s.x += K * (w.y - hx);
    s.P.noalias() -= K * PHt.transpose();
  }
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
}

FilterEstimate LinearKf::estimate(const LinearKfState& s) const {
  FilterEstimate e;
  e.rotation = s.rotation;
  e.position_m = s.x.segment<3>(0);
  e.velocity_mps = s.x.segment<3>(3);
  e.omega_world_radps = s.rotation * s.omega_body_radps;
  e.position_sigma_m = s.P.diagonal().segment<3>(0).cwiseMax(0.0).cwiseSqrt();
  e.velocity_sigma_mps = s.P.diagonal().segment<3>(3).cwiseMax(0.0).cwiseSqrt();
  return e;
}

}  // namespace locoman
