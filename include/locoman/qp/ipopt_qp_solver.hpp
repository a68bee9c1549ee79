#pragma once
/// @file
/// Ipopt (3.11, MUMPS) on a QpProblem: the cross-check solver. One
/// IpoptApplication is created and reused; exact (constant) Hessian and
/// Jacobian; bounded by max_iter, never by CPU time; print_level 0.
/// Allocates per solve (it is a reference, not the 1 kHz path).

#include <memory>

#include "locoman/qp/qp_solver.hpp"

namespace locoman {

class IpoptQpSolver final : public QpSolver {
 public:
  IpoptQpSolver(const QpSettings& settings, int max_vars);
  ~IpoptQpSolver() override;
  QpSolverKind kind() const override { return QpSolverKind::kIpopt; }
  QpResult solve(const QpProblem& problem, Eigen::Ref<VecX> x) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace locoman
