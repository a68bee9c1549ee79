#include "locoman/qp/qp_solver.hpp"

#include "locoman/core/error.hpp"
#include "locoman/qp/alglib_qp_solver.hpp"
#include "locoman/qp/ipopt_qp_solver.hpp"
#include "locoman/qp/own_active_set_solver.hpp"
#include "locoman/qp/own_ipm_solver.hpp"

namespace locoman {

namespace {
const char* const kQpStatusNames[] = {"optimal", "iteration_limit", "infeasible", "numerical_error", "invalid_problem"};
}  // namespace

EnumNames enumNames(QpStatus) { return enumNamesOf<QpStatus::kInvalidProblem>(kQpStatusNames); }

const char* qpStatusName(QpStatus status) { return enumNames(status).nameOr(static_cast<int>(status), "unknown"); }

const char* qpSolverKindName(QpSolverKind kind) {
  switch (kind) {
    case QpSolverKind::kOwn: return "own";
    case QpSolverKind::kAlglib: return "alglib";
    case QpSolverKind::kIpopt: return "ipopt";
    case QpSolverKind::kOwnActiveSet: return "own_active_set";
  }
  return "unknown";
}

QpSolverKind parseQpSolverKind(const std::string& name) {
  if (name == "own") return QpSolverKind::kOwn;
  if (name == "alglib") return QpSolverKind::kAlglib;
  if (name == "ipopt") return QpSolverKind::kIpopt;
  if (name == "own_active_set") return QpSolverKind::kOwnActiveSet;
  throw Error("unknown QP solver '" + name + "' (own, alglib, ipopt, own_active_set)");
}

bool QpSolver::acceptProblem(const QpProblem& p, bool fits, Eigen::Ref<VecX> x, QpResult& res) {
  const int n = p.numVars();
  if (n < 1 || !fits || x.size() < n) {
    res.status = QpStatus::kInvalidProblem;
    x.setZero();
    return false;
  }
  x.head(n).setZero();
  if (p.validate() != nullptr) {
    res.status = QpStatus::kInvalidProblem;
    return false;
  }
  if (p.hasCrossedBounds()) {
    res.status = QpStatus::kInfeasible;
    res.max_violation = p.maxViolation(x);
    res.objective = p.objective(x);
    return false;
  }
  return true;
}

void QpSolver::finishResult(const QpProblem& p, Eigen::Ref<VecX> x, QpResult& res) {
  const int n = p.numVars();
  if (!x.head(n).allFinite()) {
    x.head(n).setZero();
    res.status = QpStatus::kNumericalError;
  }
  res.objective = p.objective(x);
  res.max_violation = p.maxViolation(x);
}

std::unique_ptr<QpSolver> makeQpSolver(QpSolverKind kind, const QpSettings& settings, int max_vars, int max_rows,
                                       int max_rank) {
  switch (kind) {
    case QpSolverKind::kOwn: return std::make_unique<OwnIpmSolver>(settings, max_vars, max_rows, max_rank);
    case QpSolverKind::kAlglib: return std::make_unique<AlglibQpSolver>(settings, max_vars);
    case QpSolverKind::kIpopt: return std::make_unique<IpoptQpSolver>(settings, max_vars);
    case QpSolverKind::kOwnActiveSet:
      return std::make_unique<OwnActiveSetSolver>(settings, max_vars, max_rows, max_rank);
  }
  throw Error("makeQpSolver: unknown solver kind");
}

}  // namespace locoman
