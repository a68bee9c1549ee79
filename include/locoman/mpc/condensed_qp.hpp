#pragma once
/// @file
/// The condensed QP of the convex MPC (paper eq:cost subject to eq:dyn_constr,
/// eq:fric_constr, eq:swing_constr, eq:fm_constr), over the stance-foot forces:
/// swing feet have no variables (eq:swing_constr removes them). The
/// manipulation force (MpcConfig::manipulation_force) is either
///  - kDecision (the paper's form): 3 more variables per step, after that
///    step's feet, in the step's stage with the wrench map [[r_m]x; I]
///    (eq:dyn_1, eq:dyn_2), one group of 3 equality rows f_m = f_m_des
///    (eq:fm_constr), and the conditioning term 1/2 w |f_m - f_m_des|^2 (zero
///    on the equality; w = 1 N^-2 in condensed_qp.cpp), whose constant part is
///    in costConstant() so that both forms report the same eq:cost; or
///  - kKnownInput: eliminated into the free response (its wrench
///    [r_m x f_m; f_m] drives x like a known input).
///
/// Dynamics per step k (time-varying: yaw and lever arms from the reference):
///   x_{k+1} = A_k x_k + B_k (w_k + w_m,k),   w_k = G_k u_k (net foot wrench),
/// so X = X_free + T w with T_{k,j} = A_k ... A_{j+1} B_j. The cost becomes
///   1/2 u^T H u + g^T u + c0,   H = 2 (G^T Hw G + alpha I),  Hw = T^T Q T,
///   g = 2 G^T T^T Q (X_free - X_ref),  c0 = |X_free - X_ref|^2_Q,
/// and Hw (6N x 6N) is computed with an adjoint recursion over 13x6 blocks
/// (U_{i,j} = Q T_{i,j} + A_{i+1}^T U_{i+1,j}, Hw_{ij} = B_i^T U_{i,j}).
/// The QpProblem carries the factored form (d = 2 alpha, W = 2 Hw, G) and,
/// when asked, the dense H.
///
/// Friction pyramid per stance foot (eq:fric_constr), world frame, flat ground:
///   -mu fz <= fx <= mu fz,  -mu fz <= fy <= mu fz,  fz_min <= fz <= fz_max,
/// as 5 rows: fx - mu fz <= 0, fx + mu fz >= 0, fy - mu fz <= 0, fy + mu fz >= 0, fz.

#include <array>
#include <vector>

#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/mpc/srb_model.hpp"
#include "locoman/qp/qp_problem.hpp"

namespace locoman {

class CondensedQp {
 public:
  static constexpr int kRowsPerFoot = 5;

  CondensedQp(const RobotModel& model, const MpcConfig& config);

  /// Builds the QP for `in`. Returns false (and leaves a zero-variable
  /// problem) if the input is not finite. `dense_hessian` also fills H().
  bool build(const MpcInput& in, bool dense_hessian);

  const QpProblem& problem() const { return problem_; }
  int numVars() const { return problem_.numVars(); }
  int maxVars() const { return 3 * (kNumLegs + 1) * horizon_; }
  int maxRows() const { return (kRowsPerFoot * kNumLegs + 3) * horizon_; }
  int rank() const { return 6 * horizon_; }
  /// Offset of foot `leg`'s force at step k in the QP vector, -1 if swing.
  int varIndex(int k, int leg) const { return var_index_[k][leg]; }
  /// Offset of f_m at step k in the QP vector, -1 unless it is a decision variable.
  int manipulationVarIndex(int k) const { return fm_index_[k]; }
  /// c0: eq:cost = QP objective + c0.
  double costConstant() const { return cost_constant_; }

  /// Forces (per step and foot) and predicted states x_1..x_N from a QP solution.
  void unpack(const Eigen::Ref<const VecX>& u, MpcOutput& out) const;

  /// Discrete model of step k of the latest build (tests).
  const SrbMatA& Ad(int k) const { return ad_[k]; }
  const SrbMatBw& Bd(int k) const { return bd_[k]; }
  /// The reference state vector x_ref,{k+1} (13, yaw unwrapped) of the latest build.
  const SrbVec& reference(int k) const { return xref_[k]; }

 private:
  SrbMatBw& T(int k, int j) { return t_[k * horizon_ + j]; }
  SrbMatBw& U(int i, int j) { return u_[i * horizon_ + j]; }

  const RobotModel& model_;
  MpcConfig config_;
  int horizon_ = 0;
  double mass_kg_ = 0.0;
  Mat3 inertia_body_ = Mat3::Identity();
  SrbVec q_diag_ = SrbVec::Zero();
  QpProblem problem_;
  std::vector<SrbMatA> ad_;
  std::vector<SrbMatBw> bd_;
  std::vector<SrbMatBw> t_, u_;
  std::vector<SrbVec> xfree_, xref_, err_, adj_;
  std::vector<Wrench> wm_;
  std::vector<std::array<WrenchMap, kNumLegs>> wrench_maps_;
  std::array<std::array<int, kNumLegs>, kMpcMaxHorizon> var_index_{};
  std::array<int, kMpcMaxHorizon> fm_index_{};
  std::array<WrenchMap, kMpcMaxHorizon> fm_maps_{};
  std::array<Vec3, kMpcMaxHorizon> fm_known_{};
  SrbVec x0_ = SrbVec::Zero();
  VecX gw_;
  double cost_constant_ = 0.0;
};

/// The 13-vector of an MpcState (g = |gravity| in the last entry).
SrbVec srbStateVector(const MpcState& s, double gravity_mps2);

}  // namespace locoman
