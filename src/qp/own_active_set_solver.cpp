#include "locoman/qp/own_active_set_solver.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/core/error.hpp"

namespace locoman {
namespace {

/// a_p counts as linearly dependent on the active set when the part of it that
/// the active set does not explain, a_p^T z, is below this fraction of
/// a_p^T H^-1 a_p (Goldfarb-Idnani's z = 0 case, up to rounding).
constexpr double kDependenceRatio = 1e-12;

}  // namespace

OwnActiveSetSolver::OwnActiveSetSolver(const QpSettings& settings, int max_vars, int max_rows, int max_rank)
    : settings_(settings) {
  if (max_vars < 1 || max_rows < 0 || max_rank < 0) throw Error("OwnActiveSetSolver: bad capacity");
  if (settings.max_iterations < 1 || !(settings.tolerance > 0.0))
    throw Error("OwnActiveSetSolver: max_iterations must be >= 1 and tolerance > 0");
  n_ = max_vars;
  // At most n constraints can be active and linearly independent.
  const int q_max = max_vars;
  l_ = MatX::Zero(max_vars, max_vars);
  dense_gw_ = MatX::Zero(max_vars, std::max(max_rank, 1));
  v_ = MatX::Zero(max_vars, q_max);
  s_ = MatX::Zero(q_max, q_max);
  ls_ = MatX::Zero(q_max, q_max);
  x_ = x0_ = z_ = vp_ = x_backup_ = VecX::Zero(max_vars);
  w_ = r_ = mult_ = tmp_q_ = tmp_q2_ = VecX::Zero(q_max);
  const int r_max = std::max(max_rank, 1);
  m_r_ = MatX::Zero(r_max, r_max);
  p_full_ = MatX::Zero(r_max, r_max);
  lu_ = Eigen::PartialPivLU<MatX>(r_max);
  d_inv_ = VecX::Zero(max_vars);
  wr_ = yr_ = VecX::Zero(r_max);
  cx_ = lo_lim_ = up_lim_ = VecX::Zero(std::max(max_rows, 1));
  active_.assign(static_cast<std::size_t>(q_max), -1);
  active_eq_.assign(static_cast<std::size_t>(q_max), 0);
  eq_row_.assign(static_cast<std::size_t>(std::max(max_rows, 1)), 0);
  is_active_.assign(static_cast<std::size_t>(2 * std::max(max_rows, 1)), 0);
  row_begin_.assign(static_cast<std::size_t>(std::max(max_rows, 1)), 0);
  row_len_.assign(static_cast<std::size_t>(std::max(max_rows, 1)), 0);
}

bool OwnActiveSetSolver::factorHessian(const QpProblem& p) {
  const int n = p.numVars();
  auto L = l_.topLeftCorner(n, n);
  if (p.dense_hessian_valid) {
    L = p.H();
  } else {
    // Only the lower block triangle is needed by the Cholesky.
    const int r = p.rank();
    if (p.stages().empty()) {
      auto gw = dense_gw_.topLeftCorner(n, r);
      gw.noalias() = p.G().transpose() * p.W();
      L.noalias() = gw * p.G();
    } else {
      const auto G = p.G();
      const auto W = p.W();
      for (std::size_t s = 0; s < p.stages().size(); ++s) {
        const QpStage& a = p.stages()[s];
        if (a.var_count == 0) continue;
        auto gw = dense_gw_.topLeftCorner(a.var_count, r);
        gw.noalias() = G.block(a.row_offset, a.var_offset, a.row_count, a.var_count).transpose() *
                       W.middleRows(a.row_offset, a.row_count);
        for (std::size_t t = 0; t <= s; ++t) {
          const QpStage& b = p.stages()[t];
          if (b.var_count == 0) continue;
          L.block(a.var_offset, b.var_offset, a.var_count, b.var_count).noalias() =
              gw.middleCols(b.row_offset, b.row_count) *
              G.block(b.row_offset, b.var_offset, b.row_count, b.var_count);
        }
      }
    }
    L.diagonal() += p.hessianDiagonal();
  }
  Eigen::Ref<MatX> Lref(L);
  Eigen::LLT<Eigen::Ref<MatX>, Eigen::Lower> llt(Lref);
  return llt.info() == Eigen::Success && L.diagonal().allFinite();
}

bool OwnActiveSetSolver::factorStructured(const QpProblem& p) {
  const int n = p.numVars(), r = p.rank();
  if (r < 1 || p.stages().empty() || r != m_r_.rows() || !(p.hessianDiagonal().minCoeff() > 0.0)) return false;
  // G must be block-diagonal with disjoint stage row ranges.
  int next_row = 0;
  for (const QpStage& st : p.stages()) {
    if (st.row_count == 0) continue;
    if (st.row_offset < next_row) return false;
    next_row = st.row_offset + st.row_count;
  }
  auto dinv = d_inv_.head(n);
  dinv = p.hessianDiagonal().cwiseInverse();
  const auto G = p.G();
  const auto W = p.W();
  auto M = m_r_.topLeftCorner(r, r);
  M.setIdentity();
  for (const QpStage& st : p.stages()) {
    if (st.row_count == 0 || st.var_count == 0) continue;
    const auto Gs = G.block(st.row_offset, st.var_offset, st.row_count, st.var_count);
    auto Ps = p_full_.block(st.row_offset, st.row_offset, st.row_count, st.row_count);
    Ps.noalias() = Gs * dinv.segment(st.var_offset, st.var_count).asDiagonal() * Gs.transpose();
    M.middleCols(st.row_offset, st.row_count).noalias() += W.middleCols(st.row_offset, st.row_count) * Ps;
  }
  lu_.compute(M);
  return lu_.matrixLU().allFinite();
}

void OwnActiveSetSolver::applyHinv(const QpProblem& p, Eigen::Ref<VecX> io, int vb, int ve) {
  const int r = p.rank();
  const auto G = p.G();
  const auto W = p.W();
  auto t = io.segment(vb, ve - vb);
  t = t.cwiseProduct(d_inv_.segment(vb, ve - vb));
  // y = W G D^-1 a over the stages that a touches
  auto y = yr_.head(r);
  y.setZero();
  for (const QpStage& st : p.stages()) {
    if (st.var_count == 0 || st.row_count == 0) continue;
    if (st.var_offset + st.var_count <= vb || st.var_offset >= ve) continue;
    auto ws = wr_.head(st.row_count);
    ws.noalias() = G.block(st.row_offset, st.var_offset, st.row_count, st.var_count) *
                   io.segment(st.var_offset, st.var_count);
    y.noalias() += W.middleCols(st.row_offset, st.row_count) * ws;
  }
  wr_.head(r) = lu_.solve(y);
  // io = D^-1 (a - G^T (I + W P)^-1 W G D^-1 a), with io = D^-1 a already
  const auto yy = wr_.head(r);
  for (const QpStage& st : p.stages()) {
    if (st.var_count == 0 || st.row_count == 0) continue;
    auto seg = io.segment(st.var_offset, st.var_count);
    seg.noalias() -= d_inv_.segment(st.var_offset, st.var_count).asDiagonal() *
                     (G.block(st.row_offset, st.var_offset, st.row_count, st.var_count).transpose() *
                      yy.segment(st.row_offset, st.row_count));
  }
}

double OwnActiveSetSolver::bound(const QpProblem& p, int j) const {
  const int i = j >> 1;
  return (j & 1) ? -p.upper()[i] : p.lower()[i];
}

double OwnActiveSetSolver::dotA(const QpProblem& p, int j, const Eigen::Ref<const VecX>& y) const {
  const int i = j >> 1;
  const int b = row_begin_[i], len = row_len_[i];
  const auto C = p.C();
  // the MPC's rows touch one foot (3 variables)
  const double v = len == 3 ? C(i, b) * y[b] + C(i, b + 1) * y[b + 1] + C(i, b + 2) * y[b + 2]
                            : C.row(i).segment(b, len).dot(y.segment(b, len));
  return (j & 1) ? -v : v;
}

void OwnActiveSetSolver::solveA(const QpProblem& p, int j, Eigen::Ref<VecX> out) {
  const int n = p.numVars();
  const int i = j >> 1;
  const int b = row_begin_[i], len = row_len_[i];
  out.head(n).setZero();
  out.segment(b, len) = p.C().row(i).segment(b, len).transpose();
  if (j & 1) out.segment(b, len) = -out.segment(b, len);
  if (structured_) {
    applyHinv(p, out, b, b + len);
    return;
  }
  // a_j is zero before its group: the forward solve starts there.
  const auto L = l_.topLeftCorner(n, n);
  L.bottomRightCorner(n - b, n - b).triangularView<Eigen::Lower>().solveInPlace(out.segment(b, n - b));
  L.triangularView<Eigen::Lower>().transpose().solveInPlace(out.head(n));
}

void OwnActiveSetSolver::solveS(const Eigen::Ref<const VecX>& w, Eigen::Ref<VecX> r) const {
  if (q_ == 0) return;
  const auto Ls = ls_.topLeftCorner(q_, q_);
  r.head(q_) = w.head(q_);
  Ls.triangularView<Eigen::Lower>().solveInPlace(r.head(q_));
  Ls.triangularView<Eigen::Lower>().transpose().solveInPlace(r.head(q_));
}

bool OwnActiveSetSolver::addActive(int j, const Eigen::Ref<const VecX>& v, const Eigen::Ref<const VecX>& w,
                                   double atv, double mult, bool equality) {
  const int q = q_;
  const int n = static_cast<int>(x0_.size());
  if (q >= static_cast<int>(active_.size())) return false;
  // New row of the factor of S: l = Ls^-1 w, pivot sqrt(a^T H^-1 a - l^T l).
  auto l = tmp_q2_.head(q);
  l = w.head(q);
  if (q > 0) ls_.topLeftCorner(q, q).triangularView<Eigen::Lower>().solveInPlace(l);
  const double pivot2 = atv - l.squaredNorm();
  if (!(pivot2 > 0.0) || !std::isfinite(pivot2)) return false;
  ls_.row(q).head(q) = l.transpose();
  ls_(q, q) = std::sqrt(pivot2);
  s_.row(q).head(q) = w.head(q).transpose();
  s_.col(q).head(q) = w.head(q);
  s_(q, q) = atv;
  v_.col(q).head(n) = v.head(n);
  active_[q] = j;
  is_active_[j] = 1;
  // an equality row occupies both of its sides (neither may be picked again)
  if (equality) is_active_[j ^ 1] = 1;
  active_eq_[q] = equality ? 1 : 0;
  mult_[q] = mult;
  ++q_;
  return true;
}

bool OwnActiveSetSolver::dropActive(int k) {
  const int q = q_;
  is_active_[active_[k]] = 0;
  for (int i = k; i + 1 < q; ++i) {
    active_[i] = active_[i + 1];
    active_eq_[i] = active_eq_[i + 1];
    mult_[i] = mult_[i + 1];
    v_.col(i) = v_.col(i + 1);
  }
  // Remove row and column k of S.
  for (int c = k; c + 1 < q; ++c) s_.col(c).head(q) = s_.col(c + 1).head(q);
  for (int rr = k; rr + 1 < q; ++rr) s_.row(rr).head(q - 1) = s_.row(rr + 1).head(q - 1);
  --q_;
  if (q_ == 0) return true;
  // Rows before k of the factor are unchanged; refactor the trailing block.
  auto Ls = ls_.topLeftCorner(q_, q_);
  for (int rr = k; rr < q_; ++rr) {
    for (int c = 0; c <= rr; ++c) {
      double sum = s_(rr, c);
      for (int t = 0; t < c; ++t) sum -= Ls(rr, t) * Ls(c, t);
      if (c == rr) {
        if (!(sum > 0.0)) return false;
        Ls(rr, rr) = std::sqrt(sum);
      } else {
        Ls(rr, c) = sum / Ls(c, c);
      }
    }
  }
  return true;
}

void OwnActiveSetSolver::recomputeX(const QpProblem& p) {
  const int n = p.numVars();
  auto x = x_.head(n);
  x = x0_.head(n);
  if (q_ == 0) return;
  auto rhs = tmp_q_.head(q_);
  for (int k = 0; k < q_; ++k) rhs[k] = bound(p, active_[k]) - dotA(p, active_[k], x0_);
  solveS(tmp_q_, r_);
  x.noalias() += v_.topLeftCorner(n, q_) * r_.head(q_);
}

void OwnActiveSetSolver::refine(const QpProblem& p) {
  const int n = p.numVars(), r = p.rank();
  auto x = x_.head(n);
  auto h = z_.head(n);
  // h = -(H x + g), then h = H^-1 h
  if (p.dense_hessian_valid) {
    h.noalias() = p.H() * x;
  } else {
    auto gx = wr_.head(r);
    gx.noalias() = p.G() * x;
    auto wgx = yr_.head(r);
    wgx.noalias() = p.W() * gx;
    h = p.hessianDiagonal().cwiseProduct(x);
    h.noalias() += p.G().transpose() * wgx;
  }
  h += p.g();
  h = -h;
  if (structured_) {
    applyHinv(p, z_, 0, n);
  } else {
    const auto L = l_.topLeftCorner(n, n);
    L.triangularView<Eigen::Lower>().solveInPlace(h);
    L.triangularView<Eigen::Lower>().transpose().solveInPlace(h);
  }
  // dx = h + V mu with S mu = b_A - N^T (x + h): the Newton step of the
  // equality-constrained QP on the final active set
  for (int k = 0; k < q_; ++k) tmp_q_[k] = bound(p, active_[k]) - dotA(p, active_[k], x_) - dotA(p, active_[k], z_);
  solveS(tmp_q_, r_);
  x += h;
  if (q_ > 0) x.noalias() += v_.topLeftCorner(n, q_) * r_.head(q_);
}

QpResult OwnActiveSetSolver::solve(const QpProblem& p, Eigen::Ref<VecX> x_out) {
  QpResult res;
  const int n = p.numVars(), m = p.numRows();
  q_ = 0;
  const bool fits = n <= n_ && m <= static_cast<int>(row_begin_.size()) &&
                    (m == 0 || 2 * m <= static_cast<int>(is_active_.size())) &&
                    (p.rank() <= 0 || p.rank() <= dense_gw_.cols());
  if (!acceptProblem(p, fits, x_out, res)) return res;
  // Support of every row.
  if (p.groups().empty()) {
    for (int i = 0; i < m; ++i) {
      row_begin_[i] = 0;
      row_len_[i] = n;
    }
  } else {
    for (const QpGroup& g : p.groups())
      for (int i = g.row_offset; i < g.row_offset + g.row_count; ++i) {
        row_begin_[i] = g.var_offset;
        row_len_[i] = g.var_count;
      }
  }
  for (int j = 0; j < 2 * m; ++j) is_active_[j] = 0;
  int pending_equalities = 0;
  for (int i = 0; i < m; ++i) {
    eq_row_[i] = std::isfinite(p.lower()[i]) && p.lower()[i] == p.upper()[i] ? 1 : 0;
    pending_equalities += eq_row_[i];
  }

  // Cost of the set-up: n^3/3 (Cholesky of H) against 2 r^3/3 (LU of I + W P).
  const double nd = n, rd = p.rank();
  structured_ = !force_dense_ && p.hasFactoredHessian() && nd * nd * nd > 2.0 * rd * rd * rd &&
                factorStructured(p);
  if (!structured_ && !factorHessian(p)) {
    res.status = QpStatus::kNumericalError;
    res.objective = p.objective(x_out);
    res.max_violation = p.maxViolation(x_out);
    return res;
  }
  auto x0 = x0_.head(n);
  x0 = -p.g();
  if (structured_) {
    applyHinv(p, x0_, 0, n);
  } else {
    const auto L = l_.topLeftCorner(n, n);
    L.triangularView<Eigen::Lower>().solveInPlace(x0);
    L.triangularView<Eigen::Lower>().transpose().solveInPlace(x0);
  }
  auto x = x_.head(n);
  x = x0;

  const auto lo = p.lower(), up = p.upper();
  const double tol = settings_.tolerance;
  // A cold start adds each binding constraint once: the bound allows that
  // for every finite one-sided constraint plus max_iterations further changes.
  int one_sided = 0;
  for (int i = 0; i < m; ++i) {
    one_sided += (std::isfinite(lo[i]) ? 1 : 0) + (std::isfinite(up[i]) ? 1 : 0);
    // a row counts as violated beyond tolerance * max(1, |bound|)
    lo_lim_[i] = std::isfinite(lo[i]) ? lo[i] - tol * std::max(1.0, std::abs(lo[i])) : -kQpInfinity;
    up_lim_[i] = std::isfinite(up[i]) ? up[i] + tol * std::max(1.0, std::abs(up[i])) : kQpInfinity;
  }
  const int max_changes = max_changes_override_ > 0 ? max_changes_override_ : settings_.max_iterations + one_sided;
  int iterations = 0;
  QpStatus status = QpStatus::kIterationLimit;
  // A non-finite unconstrained minimiser ends the solve at once (below).
  bool done = !x.allFinite();
  while (!done) {
    // Most violated one-sided constraint (raw residual a^T x - b).
    int pick = -1;
    double worst = 0.0;
    auto cxv = cx_.head(m);
    if (p.groups().empty()) {
      if (m > 0) cxv.noalias() = p.C() * x;
    } else {
      for (const QpGroup& g : p.groups()) {
        if (g.row_count == 5 && g.var_count == 3)  // one friction pyramid
          cxv.segment<5>(g.row_offset).noalias() =
              p.C().block<5, 3>(g.row_offset, g.var_offset) * x.segment<3>(g.var_offset);
        else
          cxv.segment(g.row_offset, g.row_count).noalias() =
              p.C().block(g.row_offset, g.var_offset, g.row_count, g.var_count) *
              x.segment(g.var_offset, g.var_count);
      }
    }
    // Equality rows first, each added once (even when already satisfied) and
    // never dropped: their multipliers are free in sign.
    bool pick_equality = false;
    if (pending_equalities > 0) {
      double largest = -1.0;
      for (int i = 0; i < m; ++i) {
        if (!eq_row_[i] || is_active_[2 * i]) continue;
        const double res_i = cxv[i] - lo[i];
        if (std::abs(res_i) > largest) {
          largest = std::abs(res_i);
          pick = res_i <= 0.0 ? 2 * i : 2 * i + 1;
          worst = -std::abs(res_i);
        }
      }
      pick_equality = pick >= 0;
    }
    for (int i = 0; i < m && !pick_equality; ++i) {
      const double cx = cxv[i];
      if (cx < lo_lim_[i] && !is_active_[2 * i]) {
        const double s = cx - lo[i];
        if (s < worst) {
          worst = s;
          pick = 2 * i;
        }
      }
      if (cx > up_lim_[i] && !is_active_[2 * i + 1]) {
        const double s = up[i] - cx;
        if (s < worst) {
          worst = s;
          pick = 2 * i + 1;
        }
      }
    }
    if (pick < 0) {
      status = QpStatus::kOptimal;
      break;
    }
    double slack = worst;  // a_p^T x - b_p < 0
    double mult_p = 0.0;
    auto vp = vp_.head(n);
    solveA(p, pick, vp_);
    const double atv = dotA(p, pick, vp_);
    // Inner loop: step towards satisfying constraint `pick`, dropping active
    // constraints whose multiplier reaches zero, until it can be added.
    while (true) {
      if (iterations >= max_changes) {
        done = true;
        break;
      }
      ++iterations;
      auto w = w_.head(q_);
      for (int k = 0; k < q_; ++k) w[k] = dotA(p, active_[k], vp_);
      solveS(w_, r_);
      auto z = z_.head(n);
      z = vp;
      if (q_ > 0) z.noalias() -= v_.topLeftCorner(n, q_) * r_.head(q_);
      const double zn = dotA(p, pick, z_);
      const bool dependent = !(zn > kDependenceRatio * atv);
      if (pick_equality && dependent &&
          std::abs(slack) <= tol * std::max(1.0, std::abs(lo[pick >> 1]))) {
        // a redundant equality (implied by the active ones): nothing to add
        is_active_[pick] = is_active_[pick ^ 1] = 1;
        --pending_equalities;
        break;
      }
      // Partial (dual) step: the first active multiplier to reach zero.
      double t1 = kQpInfinity;
      int drop = -1;
      for (int k = 0; k < q_; ++k)
        if (r_[k] > 0.0 && !active_eq_[k]) {
          const double t = std::max(0.0, mult_[k]) / r_[k];
          if (t < t1) {
            t1 = t;
            drop = k;
          }
        }
      const double t2 = dependent ? kQpInfinity : -slack / zn;
      const double t = std::min(t1, t2);
      if (!std::isfinite(t)) {
        status = QpStatus::kInfeasible;
        done = true;
        break;
      }
      for (int k = 0; k < q_; ++k) mult_[k] -= t * r_[k];
      mult_p += t;
      if (std::isfinite(t2)) {
        x += t * z;
        slack += t * zn;
      }
      if (std::isfinite(t2) && t2 <= t1) {
        if (pick_equality) --pending_equalities;
        if (!addActive(pick, vp_, w_, atv, mult_p, pick_equality)) {
          status = QpStatus::kNumericalError;
          done = true;
          break;
        }
        recomputeX(p);
        if (!x.allFinite()) {
          status = QpStatus::kNumericalError;
          done = true;
        }
        break;
      }
      if (!dropActive(drop)) {
        status = QpStatus::kNumericalError;
        done = true;
        break;
      }
    }
  }
  if (status == QpStatus::kOptimal && x.allFinite()) {
    // One step of iterative refinement on the final active set: the stage
    // LU / Cholesky of an ill-conditioned H (alpha ~ 1e-5 against the
    // condensed cost) leaves ~1e-8 N; this brings it to ~1e-10.
    x_backup_.head(n) = x;
    refine(p);
    if (!x.allFinite()) x = x_backup_.head(n);
  }
  if (x.allFinite())
    x_out.head(n) = x;
  else
    status = QpStatus::kNumericalError;  // x_out stays at zero
  res.status = status;
  res.iterations = iterations;
  res.objective = p.objective(x_out);
  res.max_violation = p.maxViolation(x_out);
  return res;
}

}  // namespace locoman
