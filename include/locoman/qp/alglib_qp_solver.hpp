#pragma once
/// @file
/// ALGLIB 3.19 dense QP (minqp, DENSE-IPM by default, or BLEIC / DENSE-AUL)
/// on a QpProblem: a benchmark candidate. ALGLIB's own iteration caps apply
/// (BLEIC and DENSE-AUL take max_iterations); no CPU-time limits. Allocates
/// per solve.

#include <memory>

#include "locoman/qp/qp_solver.hpp"

namespace locoman {

enum class AlglibQpAlgorithm { kDenseIpm, kBleic, kDenseAul };

class AlglibQpSolver final : public QpSolver {
 public:
  AlglibQpSolver(const QpSettings& settings, int max_vars, AlglibQpAlgorithm algorithm = AlglibQpAlgorithm::kDenseIpm);
  ~AlglibQpSolver() override;
  QpSolverKind kind() const override { return QpSolverKind::kAlglib; }
  QpResult solve(const QpProblem& problem, Eigen::Ref<VecX> x) override;

 private:
  QpSettings settings_;
  AlglibQpAlgorithm algorithm_;
  MatX dense_h_;
};

}  // namespace locoman
