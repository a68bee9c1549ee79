#pragma once
/// @file
/// One interface for the QP solvers: the own structured interior point
/// (own_ipm_solver.hpp), the own dual active set (own_active_set_solver.hpp), ALGLIB's dense QP (alglib_qp_solver.hpp) and Ipopt
/// (ipopt_qp_solver.hpp, the cross-check). Every solver is bounded by an
/// iteration count, never by CPU time, and never returns NaN: on failure the
/// solution vector is left finite and the status says why.

#include <memory>
#include <string>

#include "locoman/core/enum_names.hpp"
#include "locoman/qp/qp_problem.hpp"

namespace locoman {

enum class QpStatus : int {
  kOptimal = 0,
  kIterationLimit = 1,   ///< max_iterations reached before the tolerances
  kInfeasible = 2,       ///< primal infeasible (e.g. lower > upper, or no point satisfies the rows)
  kNumericalError = 3,   ///< factorisation failed / non-finite iterate
  kInvalidProblem = 4,   ///< bad dimensions, NaN/inf data, inconsistent structure
};

const char* qpStatusName(QpStatus status);
/// The names qpStatusName gives (core/enum_names.hpp).
EnumNames enumNames(QpStatus);

enum class QpSolverKind : int { kOwn = 0, kAlglib = 1, kIpopt = 2, kOwnActiveSet = 3 };
const char* qpSolverKindName(QpSolverKind kind);
/// "own", "alglib", "ipopt" or "own_active_set"; throws Error otherwise.
QpSolverKind parseQpSolverKind(const std::string& name);

struct QpSettings {
  int max_iterations = 50;
  /// Optimality tolerance (scaled KKT residual and complementarity).
  double tolerance = 1e-9;
};

struct QpResult {
  QpStatus status = QpStatus::kInvalidProblem;
  int iterations = 0;
  double objective = 0.0;       ///< 1/2 x^T H x + g^T x at the returned x
  double max_violation = 0.0;   ///< largest bound violation of C x
};

class QpSolver {
 public:
  virtual ~QpSolver() = default;
  virtual QpSolverKind kind() const = 0;
  /// Solves `problem`; x must have at least problem.numVars() entries (the
  /// head is written). Whatever the status, x(0..n-1) is finite.
  virtual QpResult solve(const QpProblem& problem, Eigen::Ref<VecX> x) = 0;
  /// Warm start hint: the solver may start from x(0..n-1) on the next solve
  /// (ignored by solvers that cannot use it).
  virtual void setWarmStart(bool enabled) { (void)enabled; }

 protected:
  /// The entry checks every solver shares: sizes (`fits`: within the
  /// solver's preallocated capacity), finite data, crossed bounds. Returns
  /// true when the solve should go on (x(0..n-1) is then zero); otherwise
  /// `res` holds the status and x is zeroed as far as it reaches.
  static bool acceptProblem(const QpProblem& p, bool fits, Eigen::Ref<VecX> x, QpResult& res);
  /// The shared exit: a non-finite x becomes zero with kNumericalError, and
  /// the objective and largest violation are evaluated at the returned x.
  static void finishResult(const QpProblem& p, Eigen::Ref<VecX> x, QpResult& res);
};

/// Creates a solver sized for problems up to the given dimensions.
std::unique_ptr<QpSolver> makeQpSolver(QpSolverKind kind, const QpSettings& settings, int max_vars,
                                       int max_rows, int max_rank);

}  // namespace locoman
