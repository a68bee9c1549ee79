#pragma once
/// @file
/// Single-rigid-body (SRB) model of the convex MPC (Di Carlo et al. 2018;
/// paper eq:dyn_1, eq:dyn_2 in state-space form eq:x, eq:u, eq:A, eq:B) and its
/// exact zero-order-hold discretisation (the A_d, B_d of eq:dyn_constr).
///
/// State x = [Theta, p, omega, p_dot, g] (13; g = |gravity| is a constant
/// state so that gravity enters the linear model). The input enters through
/// the net wrench w = [tau; F] about the SRB origin: each force f at a lever
/// arm r contributes [r x f; f] (forceToWrench), so the paper's B (eq:B), with
/// one column block per foot and one for f_m, is B_i = B_w * [[r_i]x; I].
///
/// Continuous model (eq:A, eq:B):
///   Theta_dot = Rz(psi)^T omega    (small roll/pitch; the paper writes the yaw
///                                   rotation as R_z, mapping world omega to Euler rates)
///   p_dot     = v
///   omega_dot = I_world^-1 tau,    I_world = Rz I_body Rz^T
///   v_dot     = F / m - g e_z
///
/// Discretisation: the augmented matrix M = [A B_w; 0 0] is nilpotent
/// (M^3 = 0), so its exponential is exactly I + M dt + M^2 dt^2 / 2:
///   A_d = I + A dt + A^2 dt^2 / 2,   B_d = B_w dt + A B_w dt^2 / 2.
/// matrixExponential() (Pade 13 with scaling and squaring) is the general
/// route; the tests check that both agree.

#include "locoman/core/types.hpp"

namespace locoman {

constexpr int kSrbStates = 13;
using SrbMatA = Eigen::Matrix<double, kSrbStates, kSrbStates>;
using SrbMatBw = Eigen::Matrix<double, kSrbStates, 6>;
using SrbVec = Eigen::Matrix<double, kSrbStates, 1>;
using Wrench = Eigen::Matrix<double, 6, 1>;
using WrenchMap = Eigen::Matrix<double, 6, 3>;

/// State indices.
struct SrbIndex {
  static constexpr int kTheta = 0, kPos = 3, kOmega = 6, kVel = 9, kGravity = 12;
};

/// Continuous A (eq:A) for yaw psi.
SrbMatA srbContinuousA(double yaw_rad);
/// Continuous wrench input matrix B_w (eq:B with the lever arms factored out).
SrbMatBw srbContinuousBw(double yaw_rad, const Mat3& inertia_body, double mass_kg);
/// [[r]x; I]: the wrench about the SRB origin of a force at lever arm r.
WrenchMap forceToWrench(const Vec3& lever_arm_m);

/// Exact ZOH of (A, B_w) over dt (closed form of exp([A B_w; 0 0] dt), M^3 = 0).
void srbDiscretize(const SrbMatA& A, const SrbMatBw& Bw, double dt_s, SrbMatA& Ad, SrbMatBw& Bd);

/// Ad * M using the sparsity of the SRB A_d (identity plus the blocks
/// Theta<-omega, p<-v, p<-g, v<-g); equal to the dense product for any A_d of
/// srbDiscretize, at a fraction of its cost (the condensing's inner loop).
template <int Cols>
Eigen::Matrix<double, kSrbStates, Cols> srbAdTimes(const SrbMatA& Ad, const Eigen::Matrix<double, kSrbStates, Cols>& M) {
  using I = SrbIndex;
  Eigen::Matrix<double, kSrbStates, Cols> out = M;
  out.template middleRows<3>(I::kTheta).noalias() += Ad.block<3, 3>(I::kTheta, I::kOmega) * M.template middleRows<3>(I::kOmega);
  out.template middleRows<3>(I::kPos).noalias() += Ad.block<3, 3>(I::kPos, I::kVel) * M.template middleRows<3>(I::kVel);
  out.template middleRows<3>(I::kPos).noalias() += Ad.block<3, 1>(I::kPos, I::kGravity) * M.row(I::kGravity);
  out.template middleRows<3>(I::kVel).noalias() += Ad.block<3, 1>(I::kVel, I::kGravity) * M.row(I::kGravity);
  return out;
}

/// Ad^T * M with the same sparsity.
template <int Cols>
Eigen::Matrix<double, kSrbStates, Cols> srbAdTransposeTimes(const SrbMatA& Ad,
                                                            const Eigen::Matrix<double, kSrbStates, Cols>& M) {
  using I = SrbIndex;
  Eigen::Matrix<double, kSrbStates, Cols> out = M;
  out.template middleRows<3>(I::kOmega).noalias() += Ad.block<3, 3>(I::kTheta, I::kOmega).transpose() * M.template middleRows<3>(I::kTheta);
  out.template middleRows<3>(I::kVel).noalias() += Ad.block<3, 3>(I::kPos, I::kVel).transpose() * M.template middleRows<3>(I::kPos);
  out.row(I::kGravity).noalias() += Ad.block<3, 1>(I::kPos, I::kGravity).transpose() * M.template middleRows<3>(I::kPos);
  out.row(I::kGravity).noalias() += Ad.block<3, 1>(I::kVel, I::kGravity).transpose() * M.template middleRows<3>(I::kVel);
  return out;
}

/// General matrix exponential, Pade(13) with scaling and squaring
/// (Higham 2005). Allocates; used off the 1 kHz path (tests, checks).
MatX matrixExponential(const MatX& M);

/// ZOH via the matrix exponential of the augmented matrix (reference route).
void zohByMatrixExponential(const MatX& A, const MatX& B, double dt_s, MatX& Ad, MatX& Bd);

}  // namespace locoman
