#include "locoman/qp/qp_problem.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "locoman/core/error.hpp"

namespace locoman {

void QpProblem::reserve(int max_vars, int max_rows, int max_rank) {
  if (max_vars < 1 || max_rows < 0 || max_rank < 0) throw Error("QpProblem::reserve: bad capacity");
  hessian_ = MatX::Zero(max_vars, max_vars);
  constraints_ = MatX::Zero(std::max(max_rows, 1), max_vars);
  factor_weight_ = MatX::Zero(std::max(max_rank, 1), std::max(max_rank, 1));
  factor_map_ = MatX::Zero(std::max(max_rank, 1), max_vars);
  gradient_ = VecX::Zero(max_vars);
  hessian_diag_ = VecX::Zero(max_vars);
  lower_ = VecX::Zero(std::max(max_rows, 1));
  upper_ = VecX::Zero(std::max(max_rows, 1));
  scratch_ = VecX::Zero(std::max(max_vars, std::max(max_rank, 1)));
  scratch2_ = scratch_;
  if (max_rows == 0) constraints_.resize(0, max_vars);
  if (max_rank == 0) {
    factor_weight_.resize(0, 0);
    factor_map_.resize(0, max_vars);
  }
  n_ = m_ = r_ = 0;
}

void QpProblem::reset(int num_vars, int num_rows, int rank, bool clear_dense) {
  if (num_vars < 0 || num_vars > maxVars() || num_rows < 0 || num_rows > maxRows() || rank < 0 ||
      rank > maxRank())
    throw Error("QpProblem::reset: " + std::to_string(num_vars) + " variables, " +
                std::to_string(num_rows) + " rows, rank " + std::to_string(rank) +
                " exceed the reserved capacity " + std::to_string(maxVars()) + "/" +
                std::to_string(maxRows()) + "/" + std::to_string(maxRank()));
  if (clear_dense) {
    hessian_.setZero();
    constraints_.setZero();
    factor_map_.setZero();
  } else {
    // Only the blocks the previous problem wrote can be nonzero.
    for (const QpGroup& g : groups_)
      constraints_.block(g.row_offset, g.var_offset, g.row_count, g.var_count).setZero();
    for (const QpStage& s : stages_)
      factor_map_.block(s.row_offset, s.var_offset, s.row_count, s.var_count).setZero();
    if (groups_.empty()) constraints_.setZero();
    if (stages_.empty()) factor_map_.setZero();
  }
  n_ = num_vars;
  m_ = num_rows;
  r_ = rank;
  g().setZero();
  lower().setConstant(-kQpInfinity);
  upper().setConstant(kQpInfinity);
  if (r_ > 0) {
    hessianDiagonal().setZero();
    W().setZero();
  }
  groups_.clear();
  stages_.clear();
  dense_hessian_valid = clear_dense;
  objective_offset = 0.0;
}

void QpProblem::formDenseHessian(Eigen::Ref<MatX> out) const {
  auto Hn = out.topLeftCorner(n_, n_);
  Hn.setZero();
  Hn.diagonal() = hessianDiagonal();
  if (r_ == 0) return;
  if (stages_.empty()) {
    Hn.noalias() += G().transpose() * W() * G();
    return;
  }
  // Block-diagonal G: H_st = G_s^T W_st G_t, lower blocks mirrored.
  for (std::size_t s = 0; s < stages_.size(); ++s) {
    const QpStage& a = stages_[s];
    if (a.var_count == 0) continue;
    for (std::size_t t = 0; t <= s; ++t) {
      const QpStage& b = stages_[t];
      if (b.var_count == 0) continue;
      const auto Ga = factor_map_.block(a.row_offset, a.var_offset, a.row_count, a.var_count);
      const auto Gb = factor_map_.block(b.row_offset, b.var_offset, b.row_count, b.var_count);
      const auto Wab = factor_weight_.block(a.row_offset, b.row_offset, a.row_count, b.row_count);
      Hn.block(a.var_offset, b.var_offset, a.var_count, b.var_count).noalias() += Ga.transpose() * Wab * Gb;
      if (s != t)
        Hn.block(b.var_offset, a.var_offset, b.var_count, a.var_count) =
            Hn.block(a.var_offset, b.var_offset, a.var_count, b.var_count).transpose();
    }
  }
}

Eigen::Ref<const MatX> QpProblem::hessianOrForm(MatX& scratch) const {
  if (dense_hessian_valid) return H();
  if (scratch.rows() < n_ || scratch.cols() < n_) scratch.resize(maxVars(), maxVars());
  formDenseHessian(scratch);
  return scratch.topLeftCorner(n_, n_);
}

double QpProblem::objective(const Eigen::Ref<const VecX>& x) const {
  const auto xn = x.head(n_);
  double quad = 0.0;
  if (dense_hessian_valid) {
    auto hx = scratch2_.head(n_);
    hx.noalias() = H() * xn;
    quad = xn.dot(hx);
  } else {
    auto w = scratch_.head(r_);
    if (stages_.empty()) {
      w.noalias() = G() * xn;
    } else {
      for (const QpStage& st : stages_)
        w.segment(st.row_offset, st.row_count).noalias() =
            factor_map_.block(st.row_offset, st.var_offset, st.row_count, st.var_count) * xn.segment(st.var_offset, st.var_count);
    }
    auto ww = scratch2_.head(r_);
    ww.noalias() = W() * w;
    quad = xn.dot(hessianDiagonal().cwiseProduct(xn)) + w.dot(ww);
  }
  return 0.5 * quad + g().dot(xn);
}

double QpProblem::maxViolation(const Eigen::Ref<const VecX>& x) const {
  double worst = 0.0;
  if (!groups_.empty()) {
    for (const QpGroup& grp : groups_)
      for (int i = grp.row_offset; i < grp.row_offset + grp.row_count; ++i) {
        const double v = constraints_.row(i).segment(grp.var_offset, grp.var_count).dot(x.segment(grp.var_offset, grp.var_count));
        worst = std::max(worst, std::max(lower_[i] - v, v - upper_[i]));
      }
    return worst;
  }
  for (int i = 0; i < m_; ++i) {
    const double v = constraints_.row(i).head(n_).dot(x.head(n_));
    worst = std::max(worst, std::max(lower_[i] - v, v - upper_[i]));
  }
  return worst;
}

bool QpProblem::hasCrossedBounds() const {
  for (int i = 0; i < m_; ++i)
    if (lower_[i] > upper_[i]) return true;
  return false;
}

const char* QpProblem::validate() const {
  if (n_ <= 0) return "no variables";
  if (dense_hessian_valid && !H().allFinite()) return "non-finite Hessian";
  if (!g().allFinite()) return "non-finite gradient";
  if (groups_.empty()) {
    if (m_ > 0 && !C().allFinite()) return "non-finite constraint matrix";
  } else {
    for (const QpGroup& grp : groups_)
      if (grp.var_offset >= 0 && grp.var_offset + grp.var_count <= n_ && grp.row_offset >= 0 &&
          grp.row_offset + grp.row_count <= m_ &&
          !constraints_.block(grp.row_offset, grp.var_offset, grp.row_count, grp.var_count).allFinite())
        return "non-finite constraint matrix";
  }
  for (int i = 0; i < m_; ++i) {
    if (std::isnan(lower_[i]) || std::isnan(upper_[i])) return "NaN bound";
    if (lower_[i] == kQpInfinity || upper_[i] == -kQpInfinity) return "bound at the wrong infinity";
  }
  if (r_ > 0) {
    if (!hessianDiagonal().allFinite() || !W().allFinite()) return "non-finite factored Hessian";
    if (stages_.empty()) {
      if (!G().allFinite()) return "non-finite factored Hessian";
    } else {
      for (const QpStage& st : stages_)
        if (st.var_offset >= 0 && st.var_offset + st.var_count <= n_ && st.row_offset >= 0 &&
            st.row_offset + st.row_count <= r_ &&
            !factor_map_.block(st.row_offset, st.var_offset, st.row_count, st.var_count).allFinite())
          return "non-finite factored Hessian";
    }
  } else if (!dense_hessian_valid) {
    return "no Hessian (dense not valid and no factored form)";
  }
  int next_var = -1, next_row = 0;
  for (const QpGroup& grp : groups_) {
    if (grp.var_count < 0 || grp.row_count < 0 || grp.var_offset < 0 || grp.var_offset + grp.var_count > n_ ||
        grp.row_offset != next_row || grp.row_offset + grp.row_count > m_)
      return "inconsistent constraint groups";
    if (grp.var_offset < next_var) return "overlapping constraint groups";
    next_var = grp.var_offset + grp.var_count;
    next_row = grp.row_offset + grp.row_count;
  }
  if (!groups_.empty() && next_row != m_) return "constraint groups do not cover every row";
  int next_stage_var = 0;
  for (const QpStage& st : stages_) {
    if (st.var_offset != next_stage_var || st.var_count < 0 || st.var_offset + st.var_count > n_ ||
        st.row_offset < 0 || st.row_count < 0 || st.row_offset + st.row_count > r_)
      return "inconsistent Hessian stages";
    next_stage_var = st.var_offset + st.var_count;
  }
  if (!stages_.empty() && next_stage_var != n_) return "Hessian stages do not cover every variable";
  return nullptr;
}

}  // namespace locoman
