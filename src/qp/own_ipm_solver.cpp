#include "locoman/qp/own_ipm_solver.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/core/error.hpp"

namespace locoman {
namespace {

double infNorm(const Eigen::Ref<const VecX>& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

/// Inverse of a symmetric positive definite 3x3 through its Cholesky factor
/// (false if a pivot is not positive).
bool inverseSpd3(const Mat3& A, Mat3& inv) {
  const double l00s = A(0, 0);
  if (!(l00s > 0.0)) return false;
  const double l00 = std::sqrt(l00s);
  const double l10 = A(1, 0) / l00, l20 = A(2, 0) / l00;
  const double l11s = A(1, 1) - l10 * l10;
  if (!(l11s > 0.0)) return false;
  const double l11 = std::sqrt(l11s);
  const double l21 = (A(2, 1) - l20 * l10) / l11;
  const double l22s = A(2, 2) - l20 * l20 - l21 * l21;
  if (!(l22s > 0.0)) return false;
  const double l22 = std::sqrt(l22s);
  // M = L^-1 (lower), inv = M^T M
  const double m00 = 1.0 / l00, m11 = 1.0 / l11, m22 = 1.0 / l22;
  const double m10 = -l10 * m00 * m11;
  const double m21 = -l21 * m11 * m22;
  const double m20 = -(l20 * m00 + l21 * m10) * m22;
  inv(0, 0) = m00 * m00 + m10 * m10 + m20 * m20;
  inv(1, 0) = inv(0, 1) = m11 * m10 + m21 * m20;
  inv(2, 0) = inv(0, 2) = m22 * m20;
  inv(1, 1) = m11 * m11 + m21 * m21;
  inv(2, 1) = inv(1, 2) = m22 * m21;
  inv(2, 2) = m22 * m22;
  return std::isfinite(inv(0, 0) + inv(1, 1) + inv(2, 2));
}

/// w_s = G_s x_s for one stage (fixed 6x3 blocks in the MPC's shape).
template <typename GMat, typename XVec, typename WVec>
void stageTimes(const GMat& G, const QpStage& s, const XVec& x, WVec& w) {
  if (s.row_count == 6 && s.var_count % 3 == 0) {
    Eigen::Matrix<double, 6, 1> acc = Eigen::Matrix<double, 6, 1>::Zero();
    for (int v = s.var_offset; v < s.var_offset + s.var_count; v += 3)
      acc.noalias() += G.template block<6, 3>(s.row_offset, v) * x.template segment<3>(v);
    w.template segment<6>(s.row_offset) = acc;
  } else {
    w.segment(s.row_offset, s.row_count).noalias() =
        G.block(s.row_offset, s.var_offset, s.row_count, s.var_count) * x.segment(s.var_offset, s.var_count);
  }
}

/// out_s += sign * M_s^T y_s, M_s the stage block of a row-stage matrix (G) or,
/// with transposed = false, out_s += sign * M_s y_s for a column-stage matrix (X).
template <typename GMat, typename YVec, typename OutVec>
void stageTransposeTimesAdd(const GMat& G, const QpStage& s, const YVec& y, OutVec& out, double sign) {
  if (s.row_count == 6 && s.var_count % 3 == 0) {
    const Eigen::Matrix<double, 6, 1> ys = y.template segment<6>(s.row_offset);
    for (int v = s.var_offset; v < s.var_offset + s.var_count; v += 3)
      out.template segment<3>(v).noalias() += sign * (G.template block<6, 3>(s.row_offset, v).transpose() * ys);
  } else {
    out.segment(s.var_offset, s.var_count).noalias() +=
        sign * (G.block(s.row_offset, s.var_offset, s.row_count, s.var_count).transpose() * y.segment(s.row_offset, s.row_count));
  }
}

/// The common step for slacks and duals of both sides.
template <typename V>
double maxStep4(const V& sl, const V& dsl, const V& su, const V& dsu, const V& zl, const V& dzl, const V& zu,
                const V& dzu, const V& hl, const V& hu) {
  double a = 1.0;
  for (Eigen::Index i = 0; i < sl.size(); ++i) {
    if (hl[i] != 0.0) {
      if (dsl[i] < 0.0) a = std::min(a, -sl[i] / dsl[i]);
      if (dzl[i] < 0.0) a = std::min(a, -zl[i] / dzl[i]);
    }
    if (hu[i] != 0.0) {
      if (dsu[i] < 0.0) a = std::min(a, -su[i] / dsu[i]);
      if (dzu[i] < 0.0) a = std::min(a, -zu[i] / dzu[i]);
    }
  }
  return a;
}

}  // namespace

OwnIpmSolver::OwnIpmSolver(const QpSettings& settings, int max_vars, int max_rows, int max_rank)
    : settings_(settings), lu_(std::max(max_rank, 1)) {
  w_inv_ = MatX::Zero(std::max(max_rank, 1), std::max(max_rank, 1));
  k_r_ = w_inv_;
  comp_.assign(std::max(max_rank, 1), 0);
  group_of_var_.assign(max_vars, -1);
  members_.assign(std::max(max_rank, 1), 0);
  if (max_vars < 1 || max_rows < 0 || max_rank < 0) throw Error("OwnIpmSolver: bad capacity");
  if (settings.max_iterations < 1) throw Error("OwnIpmSolver: max_iterations must be >= 1");
  if (!(settings.tolerance > 0.0)) throw Error("OwnIpmSolver: tolerance must be > 0");
  const int n = max_vars, m = std::max(max_rows, 1), r = std::max(max_rank, 1);
  for (VecX* v : {&x_, &dx_, &rd_, &rhs_, &hx_, &tmp_n_, &tmp_n2_, &d_inv_free_}) *v = VecX::Zero(n);
  for (VecX* v : {&cx_, &cdx_, &sl_, &su_, &zl_, &zu_, &dsl_, &dsu_, &dzl_, &dzu_, &rpl_, &rpu_, &sigma_,
                  &v_m_, &has_l_, &has_u_})
    *v = VecX::Zero(m);
  w_r_ = VecX::Zero(r);
  y_r_ = VecX::Zero(r);
  dense_h_ = MatX::Zero(n, n);
  k_ = MatX::Zero(n, n);
  m_r_ = MatX::Zero(r, r);
  x_stage_ = MatX::Zero(n, r);
  // Run the LU once at full size so that its buffers exist.
  m_r_.setIdentity();
  lu_.compute(m_r_);
}

void OwnIpmSolver::multiplyC(const QpProblem& p, const Eigen::Ref<const VecX>& x, Eigen::Ref<VecX> out) const {
  const int m = p.numRows();
  if (m == 0) return;
  if (p.groups().empty()) {
    out.head(m).noalias() = p.C() * x.head(p.numVars());
    return;
  }
  const auto C = p.C();
  for (const QpGroup& g : p.groups())
    for (int r = g.row_offset; r < g.row_offset + g.row_count; ++r) {
      double acc = 0.0;
      for (int c = g.var_offset; c < g.var_offset + g.var_count; ++c) acc += C(r, c) * x[c];
      out[r] = acc;
    }
}

void OwnIpmSolver::multiplyCt(const QpProblem& p, const Eigen::Ref<const VecX>& v, Eigen::Ref<VecX> out) const {
  const int n = p.numVars(), m = p.numRows();
  out.head(n).setZero();
  if (m == 0) return;
  if (p.groups().empty()) {
    out.head(n).noalias() = p.C().transpose() * v.head(m);
    return;
  }
  const auto C = p.C();
  for (const QpGroup& g : p.groups())
    for (int r = g.row_offset; r < g.row_offset + g.row_count; ++r) {
      const double vr = v[r];
      for (int c = g.var_offset; c < g.var_offset + g.var_count; ++c) out[c] += C(r, c) * vr;
    }
}

void OwnIpmSolver::multiplyH(const QpProblem& p, const Eigen::Ref<const VecX>& x, Eigen::Ref<VecX> out) {
  const int n = p.numVars();
  if (p.dense_hessian_valid) {
    out.head(n).noalias() = p.H() * x.head(n);
    return;
  }
  const int r = p.rank();
  out.head(n) = p.hessianDiagonal().cwiseProduct(x.head(n));
  auto w = w_r_.head(r);
  if (p.stages().empty()) {
    w.noalias() = p.G() * x.head(n);
  } else {
    for (const QpStage& s : p.stages()) stageTimes(p.G(), s, x, w);
  }
  auto y = y_r_.head(r);
  y.noalias() = p.W() * w;
  if (p.stages().empty()) {
    out.head(n).noalias() += p.G().transpose() * y;
  } else {
    for (const QpStage& s : p.stages()) stageTransposeTimesAdd(p.G(), s, y, out, 1.0);
  }
}

bool OwnIpmSolver::formAndFactorDense(const QpProblem& p, double shift, double& max_diag) {
  const int n = p.numVars();
  const auto C = p.C();
  auto K = k_.topLeftCorner(n, n);
  if (p.dense_hessian_valid)
    K = p.H();
  else
    K = dense_h_.topLeftCorner(n, n);
  if (p.groups().empty()) {
      if (p.numRows() > 0) K.noalias() += C.transpose() * sigma_.head(p.numRows()).asDiagonal() * C;
    } else {
      for (const QpGroup& g : p.groups()) {
        const auto Cg = C.block(g.row_offset, g.var_offset, g.row_count, g.var_count);
        K.block(g.var_offset, g.var_offset, g.var_count, g.var_count).noalias() +=
            Cg.transpose() * sigma_.segment(g.row_offset, g.row_count).asDiagonal() * Cg;
      }
    }
  // A failed Cholesky is retried with a tiny diagonal shift (rounding near
  // convergence, Sigma ~ 1e14); the IPM residuals stay exact.
  max_diag = K.diagonal().cwiseAbs().maxCoeff();
  K.diagonal().array() += shift * std::max(1.0, max_diag);
  Eigen::Ref<MatX> Kref(K);
  Eigen::LLT<Eigen::Ref<MatX>> llt(Kref);
  return llt.info() == Eigen::Success;
}

bool OwnIpmSolver::factor(const QpProblem& p) {
  const auto C = p.C();
  if (!structured_) {
    double shift = 0.0, max_diag = 0.0;
    for (int attempt = 0; attempt < 5; ++attempt) {
      if (formAndFactorDense(p, shift, max_diag)) return true;
      shift = shift == 0.0 ? 1e-14 : shift * 100.0;
    }
    return false;
  }
  // Structured: explicit inverses of the group blocks of D (3x3 per foot),
  // then X_s = D_s^-1 G_s^T, P_s = G_s X_s and M = I + W P.
  const auto d = p.hessianDiagonal();
  for (std::size_t gi = 0; gi < p.groups().size(); ++gi) {
    const QpGroup& g = p.groups()[gi];
    const int c = g.var_count;
    if (c == 3) {
      Mat3 D3 = Mat3::Zero();
      for (int r = 0; r < g.row_count; ++r) {
        const Eigen::Matrix<double, 1, 3> row = C.block<1, 3>(g.row_offset + r, g.var_offset);
        D3.noalias() += sigma_[g.row_offset + r] * row.transpose() * row;
      }
      D3.diagonal() += d.segment<3>(g.var_offset);
      // With Sigma ~ 1e14 near convergence the small pivots can be lost to
      // rounding: retry with a tiny diagonal shift (the residuals stay exact).
      Mat3 inv;
      bool ok = inverseSpd3(D3, inv);
      double shift = 1e-14 * D3.diagonal().maxCoeff();
      for (int attempt = 0; attempt < 4 && !ok; ++attempt, shift *= 100.0)
        ok = inverseSpd3(D3 + shift * Mat3::Identity(), inv);
      if (!ok) return false;
      group_inv_[gi].topLeftCorner<3, 3>() = inv;
    } else {
      GroupMat Dg = C.block(g.row_offset, g.var_offset, g.row_count, c).transpose() *
                    sigma_.segment(g.row_offset, g.row_count).asDiagonal() *
                    C.block(g.row_offset, g.var_offset, g.row_count, c);
      Dg.diagonal() += d.segment(g.var_offset, c);
      Eigen::LLT<GroupMat> llt(Dg);
      double shift = 1e-14 * Dg.diagonal().maxCoeff();
      for (int attempt = 0; attempt < 4 && llt.info() != Eigen::Success; ++attempt, shift *= 100.0) {
        GroupMat Dr = Dg;
        Dr.diagonal().array() += shift;
        llt.compute(Dr);
      }
      if (llt.info() != Eigen::Success) return false;
      GroupMat inv = GroupMat::Identity(c, c);
      llt.solveInPlace(inv);
      group_inv_[gi].topLeftCorner(c, c) = inv;
    }
  }
  // Schur complement on the r wrench rows: K = W^-1 + P (Cholesky) when W is
  // well conditioned, else M = I + W P (LU); P = G D^-1 G^T is block-diagonal.
  const int r = p.rank();
  auto M = m_r_.topLeftCorner(r, r);
  if (inverse_w_)
    M = w_inv_.topLeftCorner(r, r);
  else
    M.setIdentity();
  for (const QpStage& s : p.stages()) {
    if (s.var_count == 0) continue;
    auto Xs = x_stage_.block(s.var_offset, s.row_offset, s.var_count, s.row_count);
    if (s.row_count == 6 && groupsAreTriples(p, s)) {
      // the MPC's case: 3-variable groups tile the stage; fixed-size blocks
      for (int v = s.var_offset; v < s.var_offset + s.var_count; v += 3)
        x_stage_.block<3, 6>(v, s.row_offset).noalias() =
            group_inv_[group_of_var_[v]].topLeftCorner<3, 3>() * p.G().block<6, 3>(s.row_offset, v).transpose();
    } else {
      Xs = p.G().block(s.row_offset, s.var_offset, s.row_count, s.var_count).transpose();
      applyDinvCols(p, Xs, s.var_offset);
    }
    if (s.row_count == 6) {
      Eigen::Matrix<double, 6, 6> Ps = Eigen::Matrix<double, 6, 6>::Zero();
      for (int v = 0; v < s.var_count; v += 3) {
        if (v + 3 <= s.var_count)
          Ps.noalias() += p.G().block<6, 3>(s.row_offset, s.var_offset + v) *
                          x_stage_.block<3, 6>(s.var_offset + v, s.row_offset);
        else
          Ps.noalias() += p.G().block(s.row_offset, s.var_offset + v, 6, s.var_count - v) *
                          x_stage_.block(s.var_offset + v, s.row_offset, s.var_count - v, 6);
      }
      if (inverse_w_)
        M.block<6, 6>(s.row_offset, s.row_offset) += Ps;
      else
        M.middleCols<6>(s.row_offset).noalias() += p.W().middleCols<6>(s.row_offset) * Ps;
    } else {
      if (s.row_count > 12) return false;
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12> Ps;
      Ps.noalias() = p.G().block(s.row_offset, s.var_offset, s.row_count, s.var_count) * Xs;
      if (inverse_w_)
        M.block(s.row_offset, s.row_offset, s.row_count, s.row_count) += Ps;
      else
        M.middleCols(s.row_offset, s.row_count).noalias() += p.W().middleCols(s.row_offset, s.row_count) * Ps;
    }
  }
  if (inverse_w_) {
    Eigen::Ref<MatX> Mref(M);
    Eigen::LLT<Eigen::Ref<MatX>> llt(Mref);
    return llt.info() == Eigen::Success;
  }
  lu_.compute(M);
  return M.allFinite();
}

bool OwnIpmSolver::groupsAreTriples(const QpProblem& p, const QpStage& s) const {
  for (int v = s.var_offset; v < s.var_offset + s.var_count; v += 3) {
    const int gi = group_of_var_[v];
    if (gi < 0 || p.groups()[gi].var_offset != v || p.groups()[gi].var_count != 3) return false;
  }
  return s.var_count % 3 == 0;
}

bool OwnIpmSolver::prepareInverseW(const QpProblem& p) {
  // W is block-diagonal after a permutation when its rows split into
  // independent sets (the MPC: torques, and the x, y, z forces, never share a
  // weighted state). Invert each connected component on its own.
  const int r = p.rank();
  const auto W = p.W();
  for (int i = 0; i < r; ++i) comp_[i] = i;
  auto find = [this](int i) {
    while (comp_[i] != i) i = comp_[i] = comp_[comp_[i]];
    return i;
  };
  for (int j = 0; j < r; ++j)
    for (int i = j + 1; i < r; ++i)
      if (W(i, j) != 0.0) {
        const int a = find(i), b = find(j);
        if (a != b) comp_[std::max(a, b)] = std::min(a, b);
      }
  for (int i = 0; i < r; ++i) comp_[i] = find(i);
  auto Winv = w_inv_.topLeftCorner(r, r);
  Winv.setZero();
  for (int root = 0; root < r; ++root) {
    if (comp_[root] != root) continue;
    int c = 0;
    for (int i = root; i < r; ++i)
      if (comp_[i] == root) members_[c++] = i;
    auto L = k_r_.topLeftCorner(c, c);
    for (int b = 0; b < c; ++b)
      for (int a = 0; a < c; ++a) L(a, b) = W(members_[a], members_[b]);
    Eigen::Ref<MatX> Lref(L);
    Eigen::LLT<Eigen::Ref<MatX>> llt(Lref);
    if (llt.info() != Eigen::Success) return false;
    const auto diag = L.diagonal();
    if (!(diag.minCoeff() > 1e-6 * diag.maxCoeff())) return false;  // condition above ~1e12: LU form
    auto Inv = m_r_.topLeftCorner(c, c);
    Inv.setIdentity();
    L.triangularView<Eigen::Lower>().solveInPlace(Inv);
    L.triangularView<Eigen::Lower>().transpose().solveInPlace(Inv);
    for (int b = 0; b < c; ++b)
      for (int a = 0; a < c; ++a) Winv(members_[a], members_[b]) = Inv(a, b);
  }
  return Winv.allFinite();
}

void OwnIpmSolver::applyDinv(const QpProblem& p, Eigen::Ref<VecX> v, int begin, int end) const {
  // Only variables in [begin, end) are touched; groups never straddle a stage.
  int next = begin;
  for (std::size_t gi = 0; gi < p.groups().size(); ++gi) {
    const QpGroup& g = p.groups()[gi];
    if (g.var_offset + g.var_count <= begin || g.var_count == 0) continue;
    if (g.var_offset >= end) break;
    for (int i = next; i < g.var_offset; ++i) v[i] *= d_inv_free_[i];
    if (g.var_count == 3) {
      const Vec3 t = group_inv_[gi].topLeftCorner<3, 3>() * v.segment<3>(g.var_offset);
      v.segment<3>(g.var_offset) = t;
    } else {
      GroupVec t = group_inv_[gi].topLeftCorner(g.var_count, g.var_count) * v.segment(g.var_offset, g.var_count);
      v.segment(g.var_offset, g.var_count) = t;
    }
    next = g.var_offset + g.var_count;
  }
  for (int i = next; i < end; ++i) v[i] *= d_inv_free_[i];
}

void OwnIpmSolver::applyDinvCols(const QpProblem& p, Eigen::Ref<MatX> X, int begin) const {
  // X holds the rows [begin, begin + X.rows()) of the variables.
  const int end = begin + static_cast<int>(X.rows());
  int next = begin;
  for (std::size_t gi = 0; gi < p.groups().size(); ++gi) {
    const QpGroup& g = p.groups()[gi];
    if (g.var_offset + g.var_count <= begin || g.var_count == 0) continue;
    if (g.var_offset >= end) break;
    for (int i = next; i < g.var_offset; ++i) X.row(i - begin) *= d_inv_free_[i];
    const int c = g.var_count;
    for (int col = 0; col < X.cols(); ++col) {
      if (c == 3) {
        const Vec3 t = group_inv_[gi].topLeftCorner<3, 3>() * X.block<3, 1>(g.var_offset - begin, col);
        X.block<3, 1>(g.var_offset - begin, col) = t;
      } else {
        GroupVec t = group_inv_[gi].topLeftCorner(c, c) * X.block(g.var_offset - begin, col, c, 1);
        X.block(g.var_offset - begin, col, c, 1) = t;
      }
    }
    next = g.var_offset + g.var_count;
  }
  for (int i = next; i < end; ++i) X.row(i - begin) *= d_inv_free_[i];
}

void OwnIpmSolver::applyNormal(const QpProblem& p, const Eigen::Ref<const VecX>& v, Eigen::Ref<VecX> out) {
  const int m = p.numRows();
  multiplyH(p, v, out);
  multiplyC(p, v, cdx_);
  for (int i = 0; i < m; ++i) cdx_[i] *= sigma_[i];
  multiplyCt(p, cdx_, tmp_n2_);
  out.head(p.numVars()) += tmp_n2_.head(p.numVars());
}

void OwnIpmSolver::solveFactored(const QpProblem& p, Eigen::Ref<VecX> b) {
  const int n = p.numVars();
  if (!structured_) {
    Eigen::Ref<MatX> Kref(k_.topLeftCorner(n, n));
    // The factor is already in K's lower triangle: solve with it directly.
    auto L = Kref.triangularView<Eigen::Lower>();
    L.solveInPlace(b.head(n));
    L.transpose().solveInPlace(b.head(n));
    return;
  }
  const int r = p.rank();
  applyDinv(p, b, 0, n);  // t = D^-1 b
  auto w = w_r_.head(r);
  for (const QpStage& s : p.stages()) stageTimes(p.G(), s, b, w);
  auto y = y_r_.head(r);
  if (inverse_w_) {
    auto Lk = m_r_.topLeftCorner(r, r).triangularView<Eigen::Lower>();
    Lk.solveInPlace(w);
    Lk.transpose().solveInPlace(w);
  } else {
    y.noalias() = p.W() * w;
    w = lu_.solve(y);
  }
  // dx = t - X y  (X = D^-1 G^T, stored per stage as a var x row block)
  for (const QpStage& s : p.stages()) {
    if (s.row_count == 6 && s.var_count % 3 == 0) {
      const Eigen::Matrix<double, 6, 1> ws = w.segment<6>(s.row_offset);
      for (int v = s.var_offset; v < s.var_offset + s.var_count; v += 3)
        b.segment<3>(v).noalias() -= x_stage_.block<3, 6>(v, s.row_offset) * ws;
    } else {
      b.segment(s.var_offset, s.var_count).noalias() -=
          x_stage_.block(s.var_offset, s.row_offset, s.var_count, s.row_count) * w.segment(s.row_offset, s.row_count);
    }
  }
}

QpResult OwnIpmSolver::solve(const QpProblem& p, Eigen::Ref<VecX> x_out) {
  QpResult res;
  const int n = p.numVars(), m = p.numRows();
  const bool fits = n <= x_.size() && m <= cx_.size() && (p.rank() <= 0 || p.rank() <= w_r_.size());
  if (!acceptProblem(p, fits, x_out, res)) return res;
  const bool have_d = p.hasFactoredHessian() && !p.stages().empty() && (m == 0 || !p.groups().empty()) &&
                      p.hessianDiagonal().minCoeff() > 0.0;
  for (const QpGroup& g : p.groups())
    if (g.var_count > kMaxGroupVars) {
      res.status = QpStatus::kInvalidProblem;
      return res;
    }
  // Cost of one factorisation: n^3/3 (Cholesky) vs 2 r^3/3 (LU) + small blocks.
  const double nd = n, rd = p.rank();
  structured_ = have_d && !force_dense_ && nd * nd * nd > 2.0 * rd * rd * rd;
  if (structured_) {
    d_inv_free_.head(n) = p.hessianDiagonal().cwiseInverse();
    for (int i = 0; i < n; ++i) group_of_var_[i] = -1;
    for (std::size_t gi = 0; gi < p.groups().size(); ++gi)
      for (int v = 0; v < p.groups()[gi].var_count; ++v) group_of_var_[p.groups()[gi].var_offset + v] = static_cast<int>(gi);
    inverse_w_ = !force_lu_ && prepareInverseW(p);
  } else if (!p.dense_hessian_valid) {
    p.formDenseHessian(dense_h_);
  }

  auto x = x_.head(n);
  auto dx = dx_.head(n);
  auto rd_v = rd_.head(n);
  auto rhs = rhs_.head(n);
  auto cx = cx_.head(m), cdx = cdx_.head(m);
  auto sl = sl_.head(m), su = su_.head(m), zl = zl_.head(m), zu = zu_.head(m);
  auto dsl = dsl_.head(m), dsu = dsu_.head(m), dzl = dzl_.head(m), dzu = dzu_.head(m);
  auto rpl = rpl_.head(m), rpu = rpu_.head(m), sig = sigma_.head(m), vm = v_m_.head(m);
  auto hl = has_l_.head(m), hu = has_u_.head(m);
  const auto lo = p.lower(), up = p.upper();

  int active = 0;
  for (int i = 0; i < m; ++i) {
    hl[i] = std::isfinite(lo[i]) ? 1.0 : 0.0;
    hu[i] = std::isfinite(up[i]) ? 1.0 : 0.0;
    active += static_cast<int>(hl[i] + hu[i]);
  }
  // Start (Mehrotra's heuristic for a QP): x from the least-squares problem
  // min 1/2 x^T H x + g^T x + 1/2 sum |a_j x - b_j|^2 (Sigma = I), slacks
  // from x, then both shifted to be positive and balanced.
  x.setZero();
  bool started = false;
  if (active > 0) {
    for (int i = 0; i < m; ++i) {
      sig[i] = hl[i] + hu[i];
      vm[i] = hl[i] * (hl[i] != 0.0 ? lo[i] : 0.0) + hu[i] * (hu[i] != 0.0 ? up[i] : 0.0);
    }
    if (factor(p)) {
      multiplyCt(p, v_m_, tmp_n_);
      dx = tmp_n_.head(n) - p.g();
      solveFactored(p, dx_);
      if (dx.allFinite()) {
        x = dx;
        started = true;
      }
    }
  }
  if (!started) x.setZero();
  multiplyC(p, x_, cx_);
  double min_s = kQpInfinity;
  for (int i = 0; i < m; ++i) {
    sl[i] = hl[i] != 0.0 ? cx[i] - lo[i] : 1.0;
    su[i] = hu[i] != 0.0 ? up[i] - cx[i] : 1.0;
    if (hl[i] != 0.0) min_s = std::min(min_s, sl[i]);
    if (hu[i] != 0.0) min_s = std::min(min_s, su[i]);
    zl[i] = hl[i];
    zu[i] = hu[i];
  }
  if (active > 0) {
    const double shift = std::max(-1.5 * min_s, 0.0) + 1e-2;
    for (int i = 0; i < m; ++i) {
      if (hl[i] != 0.0) sl[i] += shift;
      if (hu[i] != 0.0) su[i] += shift;
    }
    const double sz = sl.dot(zl) + su.dot(zu);
    const double ds = 0.5 * sz / (zl.sum() + zu.sum());
    const double dz = 0.5 * sz / (sl.cwiseProduct(hl).sum() + su.cwiseProduct(hu).sum());
    for (int i = 0; i < m; ++i) {
      if (hl[i] != 0.0) {
        sl[i] += ds;
        zl[i] += dz;
      }
      if (hu[i] != 0.0) {
        su[i] += ds;
        zu[i] += dz;
      }
    }
  }
  const double g_scale = std::max(1.0, infNorm(p.g()));
  double b_scale = 1.0;
  for (int i = 0; i < m; ++i) {
    if (hl[i] != 0.0) b_scale = std::max(b_scale, std::abs(lo[i]));
    if (hu[i] != 0.0) b_scale = std::max(b_scale, std::abs(up[i]));
  }
  const double tol = settings_.tolerance;

  res.status = QpStatus::kIterationLimit;
  int it = 0;
  for (; it <= settings_.max_iterations; ++it) {
    // Residuals: r_d = H x + g - C^T (zl - zu); r_p per one-sided row.
    multiplyH(p, x_, hx_);
    for (int i = 0; i < m; ++i) vm[i] = zl[i] - zu[i];
    multiplyCt(p, v_m_, tmp_n_);
    rd_v = hx_.head(n) + p.g() - tmp_n_.head(n);
    multiplyC(p, x_, cx_);
    for (int i = 0; i < m; ++i) {
      rpl[i] = hl[i] != 0.0 ? cx[i] - sl[i] - lo[i] : 0.0;
      rpu[i] = hu[i] != 0.0 ? up[i] - cx[i] - su[i] : 0.0;
    }
    const double mu = active > 0 ? (sl.dot(zl) + su.dot(zu)) / active : 0.0;
    const double rd_n = infNorm(rd_v), rp_n = std::max(infNorm(rpl), infNorm(rpu));
    if (!std::isfinite(rd_n) || !std::isfinite(rp_n) || !std::isfinite(mu)) {
      res.status = QpStatus::kNumericalError;
      break;
    }
    // Scaled criteria: dual residual against the size of its terms, the mean
    // complementarity against the objective's magnitude.
    const double d_scale = std::max({g_scale, infNorm(hx_.head(n)), infNorm(tmp_n_.head(n))});
    const double obj = 0.5 * x.dot(hx_.head(n)) + p.g().dot(x);
    const double obj_scale = std::max(1.0, std::abs(obj + p.objective_offset));
    // Refinement pays off only once Sigma has spread (late iterations).
    const bool refine = mu < 1e-3 * obj_scale;
    if (rd_n <= tol * d_scale && rp_n <= tol * b_scale && mu <= tol * obj_scale) {
      res.status = QpStatus::kOptimal;
      break;
    }
    // Farkas certificate of primal infeasibility: A^T z ~ 0 with b^T z > 0.
    if (active > 0 && it > 5) {
      const double zn = zl.sum() + zu.sum();
      if (zn > 1e6 * g_scale) {
        double btz = 0.0;
        for (int i = 0; i < m; ++i) btz += (hl[i] != 0.0 ? lo[i] * zl[i] : 0.0) - (hu[i] != 0.0 ? up[i] * zu[i] : 0.0);
        if (infNorm(tmp_n_.head(n)) < 1e-6 * zn && btz > 1e-6 * zn) {
          res.status = QpStatus::kInfeasible;
          break;
        }
      }
    }
    if (it == settings_.max_iterations) break;

    for (int i = 0; i < m; ++i) sig[i] = hl[i] * zl[i] / sl[i] + hu[i] * zu[i] / su[i];
    if (!factor(p)) {
      res.status = QpStatus::kNumericalError;
      break;
    }
    // Predictor (affine) then corrector with sigma = (mu_aff / mu)^3.
    double sigma_mu = 0.0;
    for (int pass = 0; pass < 2; ++pass) {
      // v = S^-1 r_c with r_c = s z (+ ds_aff dz_aff - sigma mu on the corrector pass)
      for (int i = 0; i < m; ++i) {
        double vl = 0.0, vu = 0.0;
        if (hl[i] != 0.0) {
          const double rc = sl[i] * zl[i] + (pass ? dsl[i] * dzl[i] - sigma_mu : 0.0);
          vl = rc / sl[i] + zl[i] / sl[i] * rpl[i];
        }
        if (hu[i] != 0.0) {
          const double rc = su[i] * zu[i] + (pass ? dsu[i] * dzu[i] - sigma_mu : 0.0);
          vu = rc / su[i] + zu[i] / su[i] * rpu[i];
        }
        vm[i] = vl - vu;
      }
      multiplyCt(p, v_m_, tmp_n_);
      rhs = -rd_v - tmp_n_.head(n);
      dx = rhs;
      solveFactored(p, dx_);
      if (!dx.allFinite()) break;
      // One step of iterative refinement against the exact normal matrix on
      // the corrector (keeps the dual residual from growing when Sigma spans ~1e18).
      if (pass == 1 && refine) {
        applyNormal(p, dx_, hx_);
        auto corr = hx_.head(n);
        corr = rhs - corr;
        solveFactored(p, hx_);
        dx += corr;
        if (!dx.allFinite()) break;
      }
      multiplyC(p, dx_, cdx_);
      for (int i = 0; i < m; ++i) {
        if (hl[i] != 0.0) {
          const double rc = sl[i] * zl[i] + (pass ? dsl[i] * dzl[i] - sigma_mu : 0.0);
          const double ds = cdx[i] + rpl[i];
          dzl[i] = -rc / sl[i] - zl[i] / sl[i] * ds;
          dsl[i] = ds;
        } else {
          dsl[i] = dzl[i] = 0.0;
        }
        if (hu[i] != 0.0) {
          const double rc = su[i] * zu[i] + (pass ? dsu[i] * dzu[i] - sigma_mu : 0.0);
          const double ds = -cdx[i] + rpu[i];
          dzu[i] = -rc / su[i] - zu[i] / su[i] * ds;
          dsu[i] = ds;
        } else {
          dsu[i] = dzu[i] = 0.0;
        }
      }
      if (pass == 0) {
        if (active == 0) break;  // unconstrained: the Newton step is exact
        const double a = maxStep4(sl, dsl, su, dsu, zl, dzl, zu, dzu, hl, hu);
        const double mu_aff = ((sl + a * dsl).dot(zl + a * dzl) + (su + a * dsu).dot(zu + a * dzu)) / active;
        const double ratio = mu > 0.0 ? mu_aff / mu : 0.0;
        sigma_mu = ratio * ratio * ratio * mu;
      }
    }
    if (!dx.allFinite()) {
      res.status = QpStatus::kNumericalError;
      break;
    }
    double a = 1.0;
    if (active > 0) {
      a = maxStep4(sl, dsl, su, dsu, zl, dzl, zu, dzu, hl, hu);
      a = std::min(1.0, 0.995 * a);
    }
    x += a * dx;
    for (int i = 0; i < m; ++i) {
      if (hl[i] != 0.0) {
        sl[i] += a * dsl[i];
        zl[i] += a * dzl[i];
      }
      if (hu[i] != 0.0) {
        su[i] += a * dsu[i];
        zu[i] += a * dzu[i];
      }
    }
  }
  res.iterations = it;
  if (!x.allFinite()) {
    res.status = QpStatus::kNumericalError;
    x_out.head(n).setZero();
  } else {
    x_out.head(n) = x;
  }
  res.objective = p.objective(x_out);
  res.max_violation = p.maxViolation(x_out);
  if (!std::isfinite(res.objective)) {
    res.status = QpStatus::kNumericalError;
    x_out.head(n).setZero();
    res.objective = 0.0;
  }
  return res;
}

}  // namespace locoman
