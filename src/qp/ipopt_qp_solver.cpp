#include "locoman/qp/ipopt_qp_solver.hpp"

#include <cmath>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "locoman/core/error.hpp"

namespace locoman {
namespace {

using Ipopt::Index;
using Ipopt::Number;

/// The QP as an Ipopt TNLP: constraints g(x) = C x with bounds, dense rows
/// restricted to the nonzero pattern of C.
class QpTnlp : public Ipopt::TNLP {
 public:
  QpTnlp(const QpProblem& p, const Eigen::Ref<const MatX>& H) : p_(p), H_(H) {
    const int n = p.numVars(), m = p.numRows();
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j)
        if (p.C()(i, j) != 0.0) {
          jrow_.push_back(i);
          jcol_.push_back(j);
        }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j)
        if (H(i, j) != 0.0 || i == j) {
          hrow_.push_back(i);
          hcol_.push_back(j);
        }
    x_ = VecX::Zero(n);
  }
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = p_.numVars();
    m = p_.numRows();
    nnz_jac_g = static_cast<Index>(jrow_.size());
    nnz_h_lag = static_cast<Index>(hrow_.size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -2e19;
      x_u[i] = 2e19;
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = std::isfinite(p_.lower()[i]) ? p_.lower()[i] : -2e19;
      g_u[i] = std::isfinite(p_.upper()[i]) ? p_.upper()[i] : 2e19;
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (init_z || init_lambda) return false;
    for (Index i = 0; i < n; ++i) x[i] = 0.0;
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& obj) override {
    Eigen::Map<const VecX> xv(x, n);
    obj = 0.5 * xv.dot(H_ * xv) + p_.g().dot(xv);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    Eigen::Map<const VecX> xv(x, n);
    Eigen::Map<VecX> gv(grad, n);
    gv = H_ * xv + p_.g();
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    Eigen::Map<const VecX> xv(x, n);
    Eigen::Map<VecX> gv(g, m);
    gv = p_.C() * xv;
    return true;
  }
  bool eval_jac_g(Index, const Number*, bool, Index, Index nele, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = jrow_[k];
        jCol[k] = jcol_[k];
      }
    } else {
      for (Index k = 0; k < nele; ++k) values[k] = p_.C()(jrow_[k], jcol_[k]);
    }
    return true;
  }
  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index nele, Index* iRow,
              Index* jCol, Number* values) override {
    if (values == nullptr) {
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = hrow_[k];
        jCol[k] = hcol_[k];
      }
    } else {
      for (Index k = 0; k < nele; ++k) values[k] = obj_factor * H_(hrow_[k], hcol_[k]);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    for (Index i = 0; i < n; ++i) x_[i] = x[i];
  }
  const VecX& solution() const { return x_; }

 private:
  const QpProblem& p_;
  Eigen::Ref<const MatX> H_;
  std::vector<int> jrow_, jcol_, hrow_, hcol_;
  VecX x_;
};

}  // namespace

struct IpoptQpSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  MatX dense_h;
  QpSettings settings;
};

IpoptQpSolver::IpoptQpSolver(const QpSettings& settings, int max_vars) : impl_(new Impl) {
  if (settings.max_iterations < 1) throw Error("IpoptQpSolver: max_iterations must be >= 1");
  impl_->settings = settings;
  impl_->dense_h = MatX::Zero(max_vars, max_vars);
  impl_->app = IpoptApplicationFactory();
  auto& o = *impl_->app->Options();
  o.SetIntegerValue("print_level", 0);
  o.SetStringValue("sb", "yes");
  o.SetIntegerValue("max_iter", settings.max_iterations);
  o.SetNumericValue("tol", settings.tolerance);
  o.SetNumericValue("constr_viol_tol", 1e-9);
  o.SetNumericValue("acceptable_tol", settings.tolerance);
  o.SetStringValue("hessian_constant", "yes");
  o.SetStringValue("jac_c_constant", "yes");
  o.SetStringValue("jac_d_constant", "yes");
  o.SetStringValue("mu_strategy", "adaptive");
  o.SetStringValue("linear_solver", "mumps");
  // A QP needs no bound relaxation: keeps the solution on the true bounds.
  o.SetNumericValue("bound_relax_factor", 0.0);
  if (impl_->app->Initialize() != Ipopt::Solve_Succeeded) throw Error("IpoptQpSolver: Ipopt initialisation failed");
}

IpoptQpSolver::~IpoptQpSolver() = default;

QpResult IpoptQpSolver::solve(const QpProblem& p, Eigen::Ref<VecX> x_out) {
  QpResult res;
  const int n = p.numVars();
  if (!acceptProblem(p, true, x_out, res)) return res;
  const Eigen::Ref<const MatX> H = p.hessianOrForm(impl_->dense_h);
  Ipopt::SmartPtr<QpTnlp> nlp = new QpTnlp(p, H);
  const Ipopt::ApplicationReturnStatus st = impl_->app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  switch (st) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      res.status = QpStatus::kOptimal;
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      res.status = QpStatus::kIterationLimit;
      break;
    case Ipopt::Infeasible_Problem_Detected:
      res.status = QpStatus::kInfeasible;
      break;
    default:
      res.status = QpStatus::kNumericalError;
  }
  if (IsValid(impl_->app->Statistics())) res.iterations = impl_->app->Statistics()->IterationCount();
  x_out.head(n) = nlp->solution();
  finishResult(p, x_out, res);
  return res;
}

}  // namespace locoman
