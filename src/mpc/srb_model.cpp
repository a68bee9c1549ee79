#include "locoman/mpc/srb_model.hpp"

#include <cmath>

#include "locoman/core/rotation.hpp"

namespace locoman {

SrbMatA srbContinuousA(double yaw_rad) {
  SrbMatA A = SrbMatA::Zero();
  A.block<3, 3>(SrbIndex::kTheta, SrbIndex::kOmega) = rotZ(yaw_rad).transpose();
  A.block<3, 3>(SrbIndex::kPos, SrbIndex::kVel) = Mat3::Identity();
  A(SrbIndex::kVel + 2, SrbIndex::kGravity) = -1.0;  // g / |g| with g = (0, 0, -|g|)
  return A;
}

SrbMatBw srbContinuousBw(double yaw_rad, const Mat3& inertia_body, double mass_kg) {
  const Mat3 Rz = rotZ(yaw_rad);
  const Mat3 inertia_world = Rz * inertia_body * Rz.transpose();
  SrbMatBw B = SrbMatBw::Zero();
  B.block<3, 3>(SrbIndex::kOmega, 0) = inertia_world.inverse();
  B.block<3, 3>(SrbIndex::kVel, 3) = Mat3::Identity() / mass_kg;
  return B;
}

WrenchMap forceToWrench(const Vec3& r) {
  WrenchMap G;
  G.topRows<3>() = skew(r);
  G.bottomRows<3>() = Mat3::Identity();
  return G;
}

void srbDiscretize(const SrbMatA& A, const SrbMatBw& Bw, double dt, SrbMatA& Ad, SrbMatBw& Bd) {
  const SrbMatA A2 = A * A;
  Ad = SrbMatA::Identity() + A * dt + A2 * (0.5 * dt * dt);
  Bd = Bw * dt + A * Bw * (0.5 * dt * dt);
}

MatX matrixExponential(const MatX& M) {
  // Higham (2005), Pade degree 13.
  static const double b[] = {64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
                             129060195264000.0,   10559470521600.0,    670442572800.0,     33522128640.0,
                             1323241920.0,        40840800.0,          960960.0,           16380.0,
                             182.0,               1.0};
  const double theta13 = 5.371920351148152;
  const Eigen::Index n = M.rows();
  const double norm1 = M.cwiseAbs().colwise().sum().maxCoeff();
  int s = 0;
  if (norm1 > theta13) s = static_cast<int>(std::ceil(std::log2(norm1 / theta13)));
  const MatX A = M / std::pow(2.0, s);
  const MatX I = MatX::Identity(n, n);
  const MatX A2 = A * A, A4 = A2 * A2, A6 = A4 * A2;
  const MatX U = A * (A6 * (b[13] * A6 + b[11] * A4 + b[9] * A2) + b[7] * A6 + b[5] * A4 + b[3] * A2 + b[1] * I);
  const MatX V = A6 * (b[12] * A6 + b[10] * A4 + b[8] * A2) + b[6] * A6 + b[4] * A4 + b[2] * A2 + b[0] * I;
  MatX E = (V - U).partialPivLu().solve(V + U);
  for (int k = 0; k < s; ++k) E = E * E;
  return E;
}

void zohByMatrixExponential(const MatX& A, const MatX& B, double dt, MatX& Ad, MatX& Bd) {
  const Eigen::Index n = A.rows(), m = B.cols();
  MatX M = MatX::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * dt;
  M.topRightCorner(n, m) = B * dt;
  const MatX E = matrixExponential(M);
  Ad = E.topLeftCorner(n, n);
  Bd = E.topRightCorner(n, m);
}

}  // namespace locoman
