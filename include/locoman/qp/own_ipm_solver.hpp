#pragma once
/// @file
/// The project's own QP solver: a primal-dual interior point method with
/// Mehrotra's predictor-corrector (Nocedal & Wright, Numerical Optimization,
/// ch. 16.6 / 14.2), written for the condensed MPC QP.
///
/// Every row lower <= c x <= upper gives up to two one-sided constraints with
/// slacks s >= 0 and duals z >= 0. Each iteration solves the normal equations
///     (H + C^T Sigma C) dx = rhs,   Sigma = Z S^-1 (diagonal),
/// in one of two ways, chosen by cost:
///  - dense: one in-place Cholesky of the n x n matrix;
///  - structured (QpProblem groups + factored Hessian H = diag(d) + G^T W G):
///    D = diag(d) + C^T Sigma C is block-diagonal by group (3x3 per foot), so
///    with P = G D^-1 G^T (block-diagonal by stage, 6x6 per step)
///        (D + G^T W G)^-1 r = D^-1 (r - G^T y),  (I + W P) y = W G D^-1 r,
///    an r x r system (60 for the MPC) instead of an n x n Cholesky (120);
///    with W^-1 formed once per solve it is the SPD W^-1 + P (Cholesky),
///    falling back to an LU of I + W P when W is nearly singular.
/// No heap allocation in solve() for problems within the reserved sizes with
/// rank equal to the reserved rank (the MPC's case).

#include <array>
#include <vector>

#include "locoman/qp/qp_solver.hpp"

namespace locoman {

class OwnIpmSolver final : public QpSolver {
 public:
  /// Largest number of variables in one constraint group (structured path).
  static constexpr int kMaxGroupVars = 6;

  OwnIpmSolver(const QpSettings& settings, int max_vars, int max_rows, int max_rank);
  QpSolverKind kind() const override { return QpSolverKind::kOwn; }
  QpResult solve(const QpProblem& problem, Eigen::Ref<VecX> x) override;

  /// Forces the dense path (tests: both paths must agree).
  void setForceDense(bool force) { force_dense_ = force; }
  /// Forces the LU form I + W P of the structured path (tests).
  void setForceLu(bool force) { force_lu_ = force; }
  /// True when the latest solve used the structured path.
  bool usedStructured() const { return structured_; }
  /// True when the structured path used the Cholesky form W^-1 + P.
  bool usedInverseW() const { return structured_ && inverse_w_; }

 private:
  using GroupMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxGroupVars, kMaxGroupVars>;
  using GroupVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxGroupVars, 1>;

  void multiplyC(const QpProblem& p, const Eigen::Ref<const VecX>& x, Eigen::Ref<VecX> out) const;
  void multiplyCt(const QpProblem& p, const Eigen::Ref<const VecX>& v, Eigen::Ref<VecX> out) const;
  void multiplyH(const QpProblem& p, const Eigen::Ref<const VecX>& x, Eigen::Ref<VecX> out);
  bool factor(const QpProblem& p);
  /// W^-1 via Cholesky of W (once per solve); false if W is (nearly) singular.
  bool prepareInverseW(const QpProblem& p);
  bool groupsAreTriples(const QpProblem& p, const QpStage& s) const;
  bool formAndFactorDense(const QpProblem& p, double shift, double& max_diag);
  /// out = (H + C^T Sigma C) v
  void applyNormal(const QpProblem& p, const Eigen::Ref<const VecX>& v, Eigen::Ref<VecX> out);
  void solveFactored(const QpProblem& p, Eigen::Ref<VecX> rhs_in_out);
  void applyDinv(const QpProblem& p, Eigen::Ref<VecX> v, int begin, int end) const;
  void applyDinvCols(const QpProblem& p, Eigen::Ref<MatX> X, int begin) const;

  QpSettings settings_;
  bool force_dense_ = false;
  bool force_lu_ = false;
  bool inverse_w_ = false;
  bool structured_ = false;
  // iterate and work vectors (sized at construction)
  VecX x_, dx_, rd_, rhs_, hx_, tmp_n_, tmp_n2_;
  VecX cx_, cdx_, sl_, su_, zl_, zu_, dsl_, dsu_, dzl_, dzu_, rpl_, rpu_, sigma_, v_m_;
  VecX has_l_, has_u_;  // 1.0 / 0.0 masks
  VecX w_r_, y_r_;
  MatX dense_h_, k_;     // dense Hessian (formed) and the normal matrix
  MatX m_r_, x_stage_;   // the Schur matrix (W^-1 + P or I + W P) and D^-1 G^T per stage
  MatX w_inv_, k_r_;     // W^-1 and the Cholesky factor of W
  std::vector<int> comp_, members_;  // connected components of W's pattern
  std::vector<int> group_of_var_;    // group index of each variable, -1 if none
  Eigen::PartialPivLU<MatX> lu_;
  std::array<Eigen::Matrix<double, kMaxGroupVars, kMaxGroupVars>, QpProblem::kMaxGroups> group_inv_;
  VecX d_inv_free_;      // 1/d for variables outside every group
};

}  // namespace locoman
