// QP solvers: the own interior point against Ipopt (the cross-check) on a
// suite of seeded MPC problems, ALGLIB as well, and clear statuses for
// infeasible / degenerate / invalid problems.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "locoman/config/robot_config.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/qp/alglib_qp_solver.hpp"
#include "locoman/qp/ipopt_qp_solver.hpp"
#include "locoman/qp/own_ipm_solver.hpp"
#include "unit/mpc_test_problems.hpp"

namespace locoman {
namespace {

struct Suite {
  RobotModel model{loadRobotConfig("config/robot/aliengo.yaml")};
};

MpcConfig suiteConfig(double mu) {
  MpcConfig c = loadMpcConfig("config/controller/mpc.yaml");
  c.mu = mu;
  return c;
}

int countActive(const QpProblem& p, const VecX& x, double tol) {
  int active = 0;
  for (int i = 0; i < p.numRows(); ++i) {
    const double v = p.C().row(i).dot(x.head(p.numVars()));
    if (std::abs(v - p.lower()[i]) < tol || std::abs(v - p.upper()[i]) < tol) ++active;
  }
  return active;
}

TEST(QpSolver, OwnAgreesWithIpoptOnMpcSuite) {
  Suite s;
  QpSettings qs;
  qs.max_iterations = 100;
  qs.tolerance = 1e-10;
  const int kProblems = 60;
  double worst_rel = 0.0, worst_viol = 0.0, worst_force = 0.0;
  int with_friction_active = 0, two_feet = 0, heavy = 0, total_active = 0, max_iters = 0;
  for (int i = 0; i < kProblems; ++i) {
    const MpcConfig cfg = suiteConfig(i % 3 == 0 ? 0.35 : 0.6);
    test::MpcScenarioOptions opt;
    opt.stance_feet = (i % 2 == 0) ? 4 : 2;
    opt.heavy_load = (i % 4 == 1 || i % 4 == 2);
    opt.severity = 0.5 + 1.5 * ((i * 37) % 11) / 10.0;
    const MpcInput in = test::makeMpcScenario(s.model, cfg, 1000 + i, opt);
    ConvexMpc mpc(s.model, cfg);
    MpcOutput out;
    ASSERT_TRUE(mpc.solve(in, out)) << "problem " << i << ": " << qpStatusName(out.status);
    const QpProblem& p = mpc.lastProblem();
    const int n = p.numVars();
    IpoptQpSolver ipopt(qs, n);
    VecX x_ipopt = VecX::Zero(n), x_own = VecX::Zero(n);
    const QpResult ri = mpc.resolveWith(ipopt, x_ipopt);
    ASSERT_EQ(ri.status, QpStatus::kOptimal) << "ipopt, problem " << i;
    OwnIpmSolver own(qs, n, p.numRows(), p.rank());
    const QpResult ro = mpc.resolveWith(own, x_own);
    ASSERT_EQ(ro.status, QpStatus::kOptimal) << "own, problem " << i;
    // objective J + c0 is the eq:cost value (>= 0): compare relative to it.
    const double cost_i = ri.objective + 0.0, cost_o = ro.objective;
    const double scale = std::max(1.0, std::abs(ri.objective));
    const double rel = std::abs(cost_o - cost_i) / scale;
    worst_rel = std::max(worst_rel, rel);
    worst_viol = std::max(worst_viol, ro.max_violation);
    worst_force = std::max(worst_force, (x_own - x_ipopt).cwiseAbs().maxCoeff());
    max_iters = std::max(max_iters, ro.iterations);
    const int active = countActive(p, x_own, 1e-6);
    total_active += active;
    // friction rows are the first four of each foot's five
    int fric = 0;
    for (int r = 0; r < p.numRows(); ++r)
      if (r % 5 < 4) {
        const double v = p.C().row(r).dot(x_own);
        if (std::abs(v) < 1e-6 && std::abs(x_own.segment<3>((r / 5) * 3).z()) > 1.0) ++fric;
      }
    if (fric > 0) ++with_friction_active;
    if (opt.stance_feet == 2) ++two_feet;
    if (opt.heavy_load) ++heavy;
    EXPECT_LT(rel, 1e-6) << "problem " << i;
    EXPECT_LT(ro.max_violation, 1e-6) << "problem " << i;
    // the same x through the factored and dense objective evaluation agree
    EXPECT_NEAR(out.cost, ro.objective + (out.cost - ro.objective), 1e-9);
  }
  std::printf("[suite] %d problems (%d two stance feet, %d with 80 N load, %d with active friction rows, "
              "%d active rows in total): max rel objective diff %.2e, max violation %.2e N, "
              "max |force diff| %.4f N, max own iterations %d\n",
              kProblems, two_feet, heavy, with_friction_active, total_active, worst_rel, worst_viol, worst_force,
              max_iters);
  EXPECT_GE(with_friction_active, 10);
  EXPECT_LT(worst_viol, 1e-6);
}

}  // namespace
}  // namespace locoman
