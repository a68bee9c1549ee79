#pragma once
/// @file
/// A dense convex QP with two-sided inequality rows,
///
///     minimise   1/2 x^T H x + g^T x
///     subject to lower <= C x <= upper      (entries may be +-infinity),
///
/// plus optional structure that the own interior-point solver exploits:
///  - *groups*: the constraint matrix is block-diagonal; each group owns a
///    contiguous range of variables and a contiguous range of rows, and its
///    rows touch only its own variables (the MPC: one friction pyramid per foot);
///  - *factored Hessian*: H = diag(d) + G^T W G with a small symmetric W
///    (r x r) and G block-diagonal by *stages* (the MPC: W is the condensed cost
///    over the net wrench per step, G maps a step's foot forces to its wrench).
/// When the factored form is set the dense H may be left unset
/// (`dense_hessian_valid = false`); solvers that need it form it with
/// formDenseHessian() into their own buffer.
///
/// All buffers are sized once with reserve(); setting a problem of that size or
/// smaller allocates nothing (the matrices are used through their top-left blocks).

#include <limits>

#include "locoman/core/fixed_vector.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

/// A group of variables with the constraint rows that act only on them.
struct QpGroup {
  int var_offset = 0;
  int var_count = 0;
  int row_offset = 0;
  int row_count = 0;
};

/// A stage of the factored Hessian: G rows [row_offset, +row_count) are
/// nonzero only in columns [var_offset, +var_count); a stage spans whole groups.
struct QpStage {
  int var_offset = 0;
  int var_count = 0;
  int row_offset = 0;
  int row_count = 0;
};

constexpr double kQpInfinity = std::numeric_limits<double>::infinity();

class QpProblem {
 public:
  static constexpr std::size_t kMaxGroups = 256;
  static constexpr std::size_t kMaxStages = 64;

  QpProblem() = default;
  /// Sizes all buffers for at most `max_vars` variables, `max_rows` rows and a
  /// factored-Hessian rank of `max_rank` (0: no factored form).
  QpProblem(int max_vars, int max_rows, int max_rank) { reserve(max_vars, max_rows, max_rank); }
  void reserve(int max_vars, int max_rows, int max_rank);

  /// Starts a problem with n variables and m rows: zeroes g, C, G, W, sets the
  /// bounds to (-inf, +inf), clears groups/stages. With clear_dense = false
  /// (fast path of a caller that writes C and G only inside groups/stages and
  /// fills H itself, if at all) only the previous problem's group/stage
  /// blocks of C and G are zeroed, H is left as is and dense_hessian_valid is
  /// set to false. Throws Error beyond capacity.
  void reset(int num_vars, int num_rows, int rank = 0, bool clear_dense = true);

  int numVars() const { return n_; }
  int numRows() const { return m_; }
  int rank() const { return r_; }
  int maxVars() const { return static_cast<int>(hessian_.rows()); }
  int maxRows() const { return static_cast<int>(constraints_.rows()); }
  int maxRank() const { return static_cast<int>(factor_weight_.rows()); }

  // ---- data (top-left blocks of the reserved buffers) ----
  auto H() { return hessian_.topLeftCorner(n_, n_); }
  auto H() const { return hessian_.topLeftCorner(n_, n_); }
  auto g() { return gradient_.head(n_); }
  auto g() const { return gradient_.head(n_); }
  auto C() { return constraints_.topLeftCorner(m_, n_); }
  auto C() const { return constraints_.topLeftCorner(m_, n_); }
  auto lower() { return lower_.head(m_); }
  auto lower() const { return lower_.head(m_); }
  auto upper() { return upper_.head(m_); }
  auto upper() const { return upper_.head(m_); }

  /// Factored Hessian parts (valid when rank() > 0).
  auto hessianDiagonal() { return hessian_diag_.head(n_); }
  auto hessianDiagonal() const { return hessian_diag_.head(n_); }
  auto W() { return factor_weight_.topLeftCorner(r_, r_); }
  auto W() const { return factor_weight_.topLeftCorner(r_, r_); }
  auto G() { return factor_map_.topLeftCorner(r_, n_); }
  auto G() const { return factor_map_.topLeftCorner(r_, n_); }

  FixedVector<QpGroup, kMaxGroups>& groups() { return groups_; }
  const FixedVector<QpGroup, kMaxGroups>& groups() const { return groups_; }
  FixedVector<QpStage, kMaxStages>& stages() { return stages_; }
  const FixedVector<QpStage, kMaxStages>& stages() const { return stages_; }

  /// True when H() holds the Hessian (set by whoever fills it).
  bool dense_hessian_valid = true;
  /// Constant c0 of the full objective J + c0 (not part of objective()); the
  /// own solver scales its complementarity tolerance by |J + c0|.
  double objective_offset = 0.0;
  bool hasFactoredHessian() const { return r_ > 0; }

  /// H = diag(d) + G^T W G into `out` (n x n block of a buffer of maxVars()).
  void formDenseHessian(Eigen::Ref<MatX> out) const;
  /// The Hessian to use: H() if valid, else formed into `scratch`.
  Eigen::Ref<const MatX> hessianOrForm(MatX& scratch) const;

  /// 1/2 x^T H x + g^T x (uses the factored form if the dense one is not valid).
  double objective(const Eigen::Ref<const VecX>& x) const;
  /// Largest violation of lower <= C x <= upper (0 when feasible).
  double maxViolation(const Eigen::Ref<const VecX>& x) const;
  /// Checks finite data and consistent groups/stages (not lower <= upper:
  /// that is infeasibility, reported by the solvers). Returns nullptr when
  /// valid, else a static description of the first problem found.
  const char* validate() const;
  /// True when some row has lower > upper (trivially infeasible).
  bool hasCrossedBounds() const;

 private:
  int n_ = 0, m_ = 0, r_ = 0;
  MatX hessian_, constraints_, factor_weight_, factor_map_;
  VecX gradient_, lower_, upper_, hessian_diag_;
  mutable VecX scratch_, scratch2_;
  FixedVector<QpGroup, kMaxGroups> groups_;
  FixedVector<QpStage, kMaxStages> stages_;
};

}  // namespace locoman
