#pragma once
/// @file
/// The project's own dual active-set QP solver (Goldfarb & Idnani 1983, "A
/// numerically stable dual method for solving strictly convex quadratic
/// programs"), written for the condensed MPC QP where only a handful of the
/// friction-pyramid rows bind at the optimum.
///
/// Every row lower <= c x <= upper gives up to two one-sided constraints
/// a_j^T x >= b_j (c x >= lower, -c x >= -upper). The method starts from the
/// unconstrained minimiser x = -H^-1 g (dual feasible, empty active set A) and
/// adds the most violated constraint p per outer iteration; on the way it may
/// drop active constraints whose multiplier would turn negative, so that every
/// iterate stays dual feasible and the objective grows monotonically.
///
/// Linear algebra: H^-1 is applied in one of two ways, set up once per solve:
///  - structured (factored Hessian H = D + G^T W G, D = diag(d) > 0, G
///    block-diagonal by stage): with P = G D^-1 G^T (block-diagonal, 6x6 per
///    step for the MPC) the push-through identity gives
///        H^-1 a = D^-1 (a - G^T (I + W P)^-1 W G D^-1 a),
///    one LU of the r x r matrix I + W P (60 x 60 for the MPC; its eigenvalues
///    are those of I + W^1/2 P W^1/2 >= 1, so it is never singular), and for a
///    row a of one foot group only its stage's 6 columns of W are touched;
///  - dense: one Cholesky H = L L^T (H formed from the factored form if the
///    problem carries only that); used when it is cheaper (n^3 <= 2 r^3, e.g.
///    two stance feet: n = 60), without the structure, if the LU result is not
///    finite, when the problem's rank differs from the reserved one (the
///    LU is sized once), or when forced (tests). The
/// active set is kept as V = H^-1 N (columns H^-1 a_i, i in A) and the Cholesky
/// factor of S = N^T H^-1 N (q x q), so that for a candidate p
///     v = H^-1 a_p,  r = S^-1 N^T v,  z = v - V r        (primal step direction)
/// costs one pair of triangular solves (a_p has the 3 nonzeros of one foot
/// group, so the forward solve starts at the group) plus O(n q). Adding p
/// appends one row to the factor of S (O(q^2)); dropping refactors S (q is
/// small). After each addition x is recomputed from the active set,
///     x = x0 + V S^-1 (b_A - N^T x0),  x0 = -H^-1 g,
/// so that rounding does not accumulate along the iterations.
///
/// Equality rows (lower == upper, finite) are handled natively: they are
/// added first, one per outer iteration and even when already satisfied
/// (so they then hold to rounding, not only to the tolerance), with a
/// multiplier free in sign, and never dropped; a dependent but satisfied
/// equality is skipped as redundant, a dependent violated one is infeasible.
///
/// Bounded by settings.max_iterations + (number of finite one-sided
/// constraints) active-set changes (additions plus drops): a cold start adds
/// each binding constraint once, and the MPC's QPs have up to about 50 of
/// them (the IPM's iteration cap alone would be too small). Statuses: optimal, iteration_limit, infeasible (crossed bounds up
/// front, or a violated constraint that no step can fix: z = 0 and no active
/// multiplier to trade), numerical_error (H not positive definite), and
/// invalid_problem. x is finite in every case. No heap allocation in solve()
/// for problems within the constructor's sizes.

#include <algorithm>
#include <vector>

#include "locoman/qp/qp_solver.hpp"

namespace locoman {

class OwnActiveSetSolver final : public QpSolver {
 public:
  OwnActiveSetSolver(const QpSettings& settings, int max_vars, int max_rows, int max_rank);
  QpSolverKind kind() const override { return QpSolverKind::kOwnActiveSet; }
  QpResult solve(const QpProblem& problem, Eigen::Ref<VecX> x) override;

  /// Number of active one-sided constraints at the latest solution.
  int activeCount() const { return q_; }
  /// Forces the dense Cholesky of H (tests: both paths must agree).
  void setForceDense(bool force) { force_dense_ = force; }
  /// Replaces the iteration bound by `max_changes` (> 0; 0 restores the
  /// default max_iterations + number of one-sided constraints). Tests.
  void setMaxChanges(int max_changes) { max_changes_override_ = std::max(0, max_changes); }
  /// True when the latest solve applied H^-1 through the structure.
  bool usedStructured() const { return structured_; }

 private:
  /// Forms H (dense from the factored form if needed) and factors it in place.
  bool factorHessian(const QpProblem& p);
  /// a_j^T y for one-sided constraint j = 2 row + side.
  double dotA(const QpProblem& p, int j, const Eigen::Ref<const VecX>& y) const;
  /// Sets up D^-1, P and the LU of I + W P; false if the result is not finite.
  bool factorStructured(const QpProblem& p);
  /// out = H^-1 out in place; `in_out` is zero outside variables [vb, ve).
  void applyHinv(const QpProblem& p, Eigen::Ref<VecX> in_out, int vb, int ve);
  /// out = H^-1 a_j.
  void solveA(const QpProblem& p, int j, Eigen::Ref<VecX> out);
  /// Appends constraint j with v = H^-1 a_j and w = N^T v to the factor of S;
  /// false when the new pivot is not positive (a_j dependent on the active set).
  bool addActive(int j, const Eigen::Ref<const VecX>& v, const Eigen::Ref<const VecX>& w, double atv, double mult,
                 bool equality);
  /// Removes active position k and refactors S; false if S lost definiteness.
  bool dropActive(int k);
  /// r = S^-1 w with the current factor.
  void solveS(const Eigen::Ref<const VecX>& w, Eigen::Ref<VecX> r) const;
  /// x = x0 + V S^-1 (b_A - N^T x0).
  void recomputeX(const QpProblem& p);
  double bound(const QpProblem& p, int j) const;
  /// One Newton step of the equality QP on the final active set (iterative refinement of x_).
  void refine(const QpProblem& p);

  QpSettings settings_;
  bool force_dense_ = false;
  bool structured_ = false;
  int max_changes_override_ = 0;
  int n_ = 0;
  int q_ = 0;
  MatX l_;                 ///< Cholesky factor of H (lower triangle)
  MatX dense_gw_;          ///< G_s^T W rows of one stage (dense Hessian formation)
  MatX v_;                 ///< columns H^-1 a_i of the active constraints
  MatX s_, ls_;            ///< S = N^T H^-1 N and its Cholesky factor
  MatX m_r_;               ///< I + W P (structured path)
  MatX p_full_;            ///< P = G D^-1 G^T (only its stage blocks are used)
  Eigen::PartialPivLU<MatX> lu_;
  VecX d_inv_, wr_, yr_;   ///< D^-1 and r-vectors
  VecX cx_, lo_lim_, up_lim_;  ///< C x and the violation limits per row
  VecX x_, x0_, z_, vp_, w_, r_, mult_, tmp_q_, tmp_q2_, x_backup_;
  std::vector<int> active_;       ///< one-sided constraint ids, position order
  std::vector<char> is_active_;   ///< per one-sided constraint id
  std::vector<char> active_eq_;   ///< per active position: an equality row (never dropped)
  std::vector<char> eq_row_;      ///< per row: lower == upper (finite)
  std::vector<int> row_begin_, row_len_;  ///< support of each row (its group's variables)
};

}  // namespace locoman
