#include "locoman/qp/alglib_qp_solver.hpp"

#include <cmath>

#include <optimization.h>

#include "locoman/core/error.hpp"

namespace locoman {

AlglibQpSolver::AlglibQpSolver(const QpSettings& settings, int max_vars, AlglibQpAlgorithm algorithm)
    : settings_(settings), algorithm_(algorithm), dense_h_(MatX::Zero(max_vars, max_vars)) {
  if (settings.max_iterations < 1) throw Error("AlglibQpSolver: max_iterations must be >= 1");
}

AlglibQpSolver::~AlglibQpSolver() = default;

QpResult AlglibQpSolver::solve(const QpProblem& p, Eigen::Ref<VecX> x_out) {
  QpResult res;
  const int n = p.numVars(), m = p.numRows();
  if (!acceptProblem(p, true, x_out, res)) return res;
  const Eigen::Ref<const MatX> H = p.hessianOrForm(dense_h_);
  try {
    alglib::real_2d_array a;
    a.setlength(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) a[i][j] = H(i, j);
    alglib::real_1d_array b, s;
    b.setlength(n);
    s.setlength(n);
    for (int i = 0; i < n; ++i) {
      b[i] = p.g()[i];
      s[i] = 1.0;
    }
    alglib::minqpstate state;
    alglib::minqpcreate(n, state);
    alglib::minqpsetquadraticterm(state, a, true);
    alglib::minqpsetlinearterm(state, b);
    alglib::minqpsetscale(state, s);
    if (m > 0) {
      alglib::real_2d_array c;
      alglib::real_1d_array al, au;
      c.setlength(m, n);
      al.setlength(m);
      au.setlength(m);
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j < n; ++j) c[i][j] = p.C()(i, j);
        al[i] = std::isfinite(p.lower()[i]) ? p.lower()[i] : alglib::fp_neginf;
        au[i] = std::isfinite(p.upper()[i]) ? p.upper()[i] : alglib::fp_posinf;
      }
      alglib::minqpsetlc2dense(state, c, al, au, m);
    }
    switch (algorithm_) {
      case AlglibQpAlgorithm::kDenseIpm:
        alglib::minqpsetalgodenseipm(state, settings_.tolerance);
        break;
      case AlglibQpAlgorithm::kBleic:
        alglib::minqpsetalgobleic(state, 0.0, 0.0, settings_.tolerance, settings_.max_iterations);
        break;
      case AlglibQpAlgorithm::kDenseAul:
        alglib::minqpsetalgodenseaul(state, settings_.tolerance, 1.0e4, settings_.max_iterations);
        break;
    }
    alglib::minqpoptimize(state);
    alglib::real_1d_array xs;
    alglib::minqpreport rep;
    alglib::minqpresults(state, xs, rep);
    res.iterations = static_cast<int>(rep.outeriterationscount + rep.inneriterationscount);
    const int t = static_cast<int>(rep.terminationtype);
    if (t > 0) {
      res.status = QpStatus::kOptimal;
      if (t == 5) res.status = QpStatus::kIterationLimit;
    } else if (t == -3 || t == -2) {
      res.status = QpStatus::kInfeasible;
    } else {
      res.status = QpStatus::kNumericalError;
    }
    if (res.status == QpStatus::kOptimal || res.status == QpStatus::kIterationLimit)
      for (int i = 0; i < n; ++i) x_out[i] = xs[i];
  } catch (const alglib::ap_error& e) {
    res.status = QpStatus::kNumericalError;
  }
  finishResult(p, x_out, res);
  return res;
}

}  // namespace locoman
