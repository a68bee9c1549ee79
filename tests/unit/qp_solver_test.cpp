// QP solvers: the own interior point against Ipopt (the cross-check) on a
// suite of seeded MPC problems, ALGLIB as well, and clear statuses for
// infeasible / degenerate / invalid problems.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/qp/alglib_qp_solver.hpp"
#include "locoman/qp/ipopt_qp_solver.hpp"
#include "locoman/qp/own_active_set_solver.hpp"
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
  double alglib_rel = 0.0, alglib_viol = 0.0, alglib_force = 0.0;
  double as_rel = 0.0, as_viol = 0.0, as_force = 0.0;
  int as_max_iters = 0;
  int with_friction_active = 0, two_feet = 0, heavy = 0, total_active = 0, max_iters = 0;
  for (int i = 0; i < kProblems; ++i) {
    const MpcConfig cfg = suiteConfig(i % 3 == 0 ? 0.35 : 0.6);
    test::MpcScenarioOptions opt;
    opt.stance_feet = (i % 2 == 0) ? 4 : 2;
    opt.heavy_load = (i % 4 == 1 || i % 4 == 2);
    opt.severity = 0.5 + 1.5 * ((i * 37) % 11) / 10.0;
    const MpcInput in = test::makeMpcScenario(s.model, cfg, 1000 + i, opt);
    ConvexMpc mpc(s.model, cfg);  // the own solver with the shipped settings
    MpcOutput out;
    ASSERT_TRUE(mpc.solve(in, out)) << "problem " << i << ": " << qpStatusName(out.status);
    const QpProblem& p = mpc.lastProblem();
    const int n = p.numVars();
    VecX x_own = VecX::Zero(n);
    OwnIpmSolver own(QpSettings{cfg.max_iterations, cfg.tolerance}, n, p.numRows(), p.rank());
    const QpResult ro = mpc.resolveWith(own, x_own);
    ASSERT_EQ(ro.status, QpStatus::kOptimal) << "own, problem " << i;
    IpoptQpSolver ipopt(qs, n);
    VecX x_ipopt = VecX::Zero(n);
    const QpResult ri = mpc.resolveWith(ipopt, x_ipopt);
    ASSERT_EQ(ri.status, QpStatus::kOptimal) << "ipopt, problem " << i;
    // relative to the eq:cost value (objective + c0 >= 0)
    const double c0 = p.objective_offset;
    const double scale = std::max(1.0, std::abs(ri.objective + c0));
    const double rel = std::abs(ro.objective - ri.objective) / scale;
    worst_rel = std::max(worst_rel, rel);
    worst_viol = std::max(worst_viol, ro.max_violation);
    worst_force = std::max(worst_force, (x_own - x_ipopt).cwiseAbs().maxCoeff());
    max_iters = std::max(max_iters, ro.iterations);
    EXPECT_LT(ri.max_violation, 1e-6);
    AlglibQpSolver alglib(qs, n);
    VecX x_alglib = VecX::Zero(n);
    const QpResult ra = mpc.resolveWith(alglib, x_alglib);
    ASSERT_EQ(ra.status, QpStatus::kOptimal) << "alglib, problem " << i;
    alglib_rel = std::max(alglib_rel, std::abs(ra.objective - ri.objective) / scale);
    alglib_viol = std::max(alglib_viol, ra.max_violation);
    alglib_force = std::max(alglib_force, (x_alglib - x_ipopt).cwiseAbs().maxCoeff());
    // the own dual active set with the shipped settings
    OwnActiveSetSolver as(QpSettings{cfg.max_iterations, cfg.tolerance}, n, p.numRows(), p.rank());
    VecX x_as = VecX::Zero(n);
    const QpResult rs = mpc.resolveWith(as, x_as);
    ASSERT_EQ(rs.status, QpStatus::kOptimal) << "own_active_set, problem " << i;
    const double rel_as = std::abs(rs.objective - ri.objective) / scale;
    as_rel = std::max(as_rel, rel_as);
    as_viol = std::max(as_viol, rs.max_violation);
    as_force = std::max(as_force, (x_as - x_ipopt).cwiseAbs().maxCoeff());
    as_max_iters = std::max(as_max_iters, rs.iterations);
    EXPECT_LT(rel_as, 1e-6) << "own_active_set, problem " << i;
    EXPECT_LT(rs.max_violation, 1e-6) << "own_active_set, problem " << i;
    // the objective of an exact active-set solution is never above the interior point's
    EXPECT_LE(rs.objective, ro.objective + 1e-9 * scale) << "problem " << i;
    const int active = countActive(p, x_own, 1e-4);
    total_active += active;
    // friction rows are the first four of each foot's five
    int fric = 0;
    for (int r = 0; r < p.numRows(); ++r)
      if (r % 5 < 4) {
        const double v = p.C().row(r).dot(x_own);
        if (std::abs(v) < 1e-4 && std::abs(x_own.segment<3>((r / 5) * 3).z()) > 1.0) ++fric;
      }
    if (fric > 0) ++with_friction_active;
    if (opt.stance_feet == 2) ++two_feet;
    if (opt.heavy_load) ++heavy;
    EXPECT_LT(rel, 1e-6) << "problem " << i;
    EXPECT_LT(ro.max_violation, 1e-6) << "problem " << i;
  }
  std::printf("[suite] %d problems (%d two stance feet, %d with 80 N load, %d with active friction rows, "
              "%d active rows in total): max rel objective diff %.2e, max violation %.2e N, "
              "max |force diff| %.4f N, max own iterations %d\n",
              kProblems, two_feet, heavy, with_friction_active, total_active, worst_rel, worst_viol, worst_force,
              max_iters);
  std::printf("[suite] alglib (DENSE-IPM) vs ipopt: max rel objective diff %.2e, max violation %.2e N, "
              "max |force diff| %.4f N\n",
              alglib_rel, alglib_viol, alglib_force);
  std::printf("[suite] own_active_set vs ipopt: max rel objective diff %.2e, max violation %.2e N, "
              "max |force diff| %.4f N, max iterations %d\n",
              as_rel, as_viol, as_force, as_max_iters);
  EXPECT_LT(alglib_rel, 1e-6);
  EXPECT_LT(as_viol, 1e-6);
  EXPECT_LT(as_force, 0.5);
  EXPECT_GE(with_friction_active, 10);
  EXPECT_GE(two_feet, 25);
  EXPECT_GE(heavy, 25);
  EXPECT_LT(worst_viol, 1e-6);
  EXPECT_LT(worst_force, 0.5);
}

// The structured paths (W^-1 + P Cholesky, I + W P LU) and the dense
// Cholesky give the same solution; ALGLIB agrees as well.
TEST(QpSolver, PathsAndAlglibAgree) {
  Suite s;
  const MpcConfig cfg = suiteConfig(0.4);
  QpSettings qs{100, 1e-10};
  for (int i = 0; i < 8; ++i) {
    test::MpcScenarioOptions opt;
    opt.stance_feet = (i % 2 == 0) ? 4 : 2;
    opt.heavy_load = i % 3 == 0;
    opt.severity = 1.5;
    ConvexMpc mpc(s.model, cfg);
    MpcOutput out;
    ASSERT_TRUE(mpc.solve(test::makeMpcScenario(s.model, cfg, 300 + i, opt), out));
    const QpProblem& p = mpc.lastProblem();
    const int n = p.numVars();
    OwnIpmSolver chol(qs, n, p.numRows(), p.rank()), lu(qs, n, p.numRows(), p.rank()),
        dense(qs, n, p.numRows(), p.rank());
    lu.setForceLu(true);
    dense.setForceDense(true);
    VecX xc = VecX::Zero(n), xl = VecX::Zero(n), xd = VecX::Zero(n), xa = VecX::Zero(n);
    const QpResult rc = chol.solve(p, xc), rl = lu.solve(p, xl), rd = dense.solve(p, xd);
    ASSERT_EQ(rc.status, QpStatus::kOptimal);
    ASSERT_EQ(rl.status, QpStatus::kOptimal);
    ASSERT_EQ(rd.status, QpStatus::kOptimal);
    EXPECT_FALSE(dense.usedStructured());
    if (n > 80) {
      EXPECT_TRUE(chol.usedInverseW());
      EXPECT_TRUE(lu.usedStructured());
      EXPECT_FALSE(lu.usedInverseW());
    }
    const double scale = std::max(1.0, std::abs(rd.objective));
    EXPECT_LT(std::abs(rc.objective - rd.objective) / scale, 1e-8);
    EXPECT_LT(std::abs(rl.objective - rd.objective) / scale, 1e-8);
    AlglibQpSolver alglib(qs, n);
    const QpResult ra = alglib.solve(p, xa);
    ASSERT_EQ(ra.status, QpStatus::kOptimal) << "alglib " << i;
    EXPECT_LT(std::abs(ra.objective - rd.objective) / std::max(1.0, std::abs(rd.objective + (out.cost - out.cost))),
              1e-6);
    EXPECT_LT(ra.max_violation, 1e-6);
  }
}

// The active set's structured H^-1 (LU of I + W P) and its dense Cholesky
// give the same solution, and the same as the interior point.
TEST(QpSolver, ActiveSetPathsAgree) {
  Suite s;
  const MpcConfig cfg = suiteConfig(0.4);
  QpSettings qs{cfg.max_iterations, cfg.tolerance};
  int structured = 0;
  for (int i = 0; i < 8; ++i) {
    test::MpcScenarioOptions opt;
    opt.stance_feet = (i % 2 == 0) ? 4 : 2;
    opt.heavy_load = i % 3 == 0;
    opt.severity = 1.5;
    ConvexMpc mpc(s.model, cfg);
    MpcOutput out;
    ASSERT_TRUE(mpc.solve(test::makeMpcScenario(s.model, cfg, 300 + i, opt), out));
    const QpProblem& p = mpc.lastProblem();
    const int n = p.numVars();
    OwnActiveSetSolver fast(qs, n, p.numRows(), p.rank()), dense(qs, n, p.numRows(), p.rank());
    dense.setForceDense(true);
    OwnIpmSolver ipm(QpSettings{100, 1e-10}, n, p.numRows(), p.rank());
    VecX xf = VecX::Zero(n), xd = VecX::Zero(n), xi = VecX::Zero(n);
    const QpResult rf = fast.solve(p, xf), rd = dense.solve(p, xd), ri = ipm.solve(p, xi);
    ASSERT_EQ(rf.status, QpStatus::kOptimal) << i;
    ASSERT_EQ(rd.status, QpStatus::kOptimal) << i;
    ASSERT_EQ(ri.status, QpStatus::kOptimal) << i;
    EXPECT_FALSE(dense.usedStructured());
    EXPECT_EQ(fast.usedStructured(), n > 80) << i;  // n^3 > 2 r^3 with r = 60
    structured += fast.usedStructured() ? 1 : 0;
    EXPECT_EQ(fast.activeCount(), dense.activeCount()) << i;
    EXPECT_LT((xf - xd).cwiseAbs().maxCoeff(), 1e-6) << i;
    const double scale = std::max(1.0, std::abs(ri.objective + mpc.lastProblem().objective_offset));
    EXPECT_LT(std::abs(rf.objective - ri.objective) / scale, 1e-6) << i;
    EXPECT_LT(rf.max_violation, 1e-6);
    // the factored problem and its dense Hessian give the same result
    QpProblem plain(n, p.numRows(), 0);
    plain.reset(n, p.numRows());
    p.formDenseHessian(plain.H());
    plain.g() = p.g();
    plain.C() = p.C();
    plain.lower() = p.lower();
    plain.upper() = p.upper();
    OwnActiveSetSolver nofactor(qs, n, p.numRows(), 0);
    VecX xp = VecX::Zero(n);
    const QpResult rp = nofactor.solve(plain, xp);
    ASSERT_EQ(rp.status, QpStatus::kOptimal) << i;
    EXPECT_FALSE(nofactor.usedStructured());
    EXPECT_LT((xp - xd).cwiseAbs().maxCoeff(), 1e-6) << i;
  }
  EXPECT_EQ(structured, 4);  // the 4 four-foot problems, with the shipped known-input f_m form (mpc.yaml)
}

QpProblem smallProblem(int n, int m) {
  QpProblem p(n, m, 0);
  p.reset(n, m);
  return p;
}

TEST(QpSolver, HandCheckedBoundAndUnconstrained) {
  QpSettings qs;
  // min (x0 - 2)^2 + (x1 + 1)^2  s.t.  x0 <= 1, x0 + x1 >= 0.5
  QpProblem p = smallProblem(2, 2);
  p.H() << 2, 0, 0, 2;
  p.g() << -4, 2;
  p.C() << 1, 0, 1, 1;
  p.upper()[0] = 1.0;
  p.lower()[1] = 0.5;
  for (QpSolverKind kind : {QpSolverKind::kOwn, QpSolverKind::kAlglib, QpSolverKind::kIpopt, QpSolverKind::kOwnActiveSet}) {
    auto solver = makeQpSolver(kind, qs, 2, 2, 0);
    VecX x = VecX::Zero(2);
    const QpResult r = solver->solve(p, x);
    ASSERT_EQ(r.status, QpStatus::kOptimal) << qpSolverKindName(kind);
    EXPECT_NEAR(x[0], 1.0, 1e-6) << qpSolverKindName(kind);
    EXPECT_NEAR(x[1], -0.5, 1e-6) << qpSolverKindName(kind);
  }
  for (AlglibQpAlgorithm algo : {AlglibQpAlgorithm::kBleic, AlglibQpAlgorithm::kDenseAul}) {
    AlglibQpSolver solver(qs, 2, algo);
    VecX x = VecX::Zero(2);
    ASSERT_EQ(solver.solve(p, x).status, QpStatus::kOptimal);
    EXPECT_NEAR(x[0], 1.0, 1e-5);
    EXPECT_NEAR(x[1], -0.5, 1e-5);
  }
  // no rows: the Newton step is exact
  QpProblem u = smallProblem(3, 0);
  u.H() << 4, 1, 0, 1, 3, 0, 0, 0, 2;
  u.g() << 1, -2, 3;
  OwnIpmSolver own(qs, 3, 0, 0);
  VecX x = VecX::Zero(3);
  ASSERT_EQ(own.solve(u, x).status, QpStatus::kOptimal);
  const VecX ref = u.H().llt().solve(-u.g());
  EXPECT_LT((x - ref).cwiseAbs().maxCoeff(), 1e-12);
}

// Redundant rows, a row that is a multiple of another and an equality row
// (lower = upper): the dual active set takes its z = 0 branch and still ends
// at the right point; all solvers agree.
TEST(QpSolver, DependentAndEqualityRows) {
  QpSettings qs;
  // min (x0 - 2)^2 + (x1 - 2)^2  s.t.  x0 + x1 <= 1 (twice), 2 x0 + 2 x1 <= 2, x0 = 0.25
  QpProblem p = smallProblem(2, 4);
  p.H() << 2, 0, 0, 2;
  p.g() << -4, -4;
  p.C() << 1, 1, 1, 1, 2, 2, 1, 0;
  p.upper()[0] = 1.0;
  p.upper()[1] = 1.0;
  p.upper()[2] = 2.0;
  p.lower()[3] = 0.25;
  p.upper()[3] = 0.25;
  for (QpSolverKind kind : {QpSolverKind::kOwn, QpSolverKind::kIpopt, QpSolverKind::kOwnActiveSet}) {
    auto solver = makeQpSolver(kind, qs, 2, 4, 0);
    VecX x = VecX::Zero(2);
    const QpResult r = solver->solve(p, x);
    ASSERT_EQ(r.status, QpStatus::kOptimal) << qpSolverKindName(kind);
    EXPECT_NEAR(x[0], 0.25, 1e-6) << qpSolverKindName(kind);
    EXPECT_NEAR(x[1], 0.75, 1e-6) << qpSolverKindName(kind);
  }
  // the active-set iteration cap gives a status and a finite x
  Suite s;
  const MpcConfig cfg = suiteConfig(0.35);
  test::MpcScenarioOptions opt;
  opt.severity = 2.0;
  opt.heavy_load = true;
  ConvexMpc mpc(s.model, cfg);
  MpcOutput out;
  ASSERT_TRUE(mpc.solve(test::makeMpcScenario(s.model, cfg, 1002, opt), out));
  const QpProblem& big = mpc.lastProblem();
  OwnActiveSetSolver full(qs, big.numVars(), big.numRows(), big.rank());
  VecX xf = VecX::Zero(big.numVars());
  const QpResult rf = full.solve(big, xf);
  ASSERT_EQ(rf.status, QpStatus::kOptimal);
  ASSERT_GT(full.activeCount(), 2);
  int one_sided = 0;
  for (int i = 0; i < big.numRows(); ++i)
    one_sided += (std::isfinite(big.lower()[i]) ? 1 : 0) + (std::isfinite(big.upper()[i]) ? 1 : 0);
  EXPECT_LE(rf.iterations, qs.max_iterations + one_sided);
  EXPECT_GE(rf.iterations, full.activeCount());
  OwnActiveSetSolver capped(qs, big.numVars(), big.numRows(), big.rank());
  capped.setMaxChanges(2);
  VecX xc = VecX::Zero(big.numVars());
  const QpResult rc = capped.solve(big, xc);
  EXPECT_EQ(rc.status, QpStatus::kIterationLimit);
  EXPECT_EQ(rc.iterations, 2);
  EXPECT_TRUE(xc.allFinite());
  EXPECT_GT(rc.max_violation, 1e-6);
}

// Equality rows with multipliers of both signs, one redundant equality and an
// inequality: the dual active set keeps the equalities exact (to rounding,
// not only to the tolerance) and agrees with Ipopt.
TEST(QpSolver, ActiveSetEqualitiesExactWithFreeSignMultipliers) {
  QpSettings qs;
  // min (x0-2)^2 + (x1-2)^2 + x2^2 + (x3+1)^2
  // s.t. x0 + x1 = 1 (pulls down), x0 - x2 = 3 (pushes up), 2 x0 + 2 x1 = 2 (redundant), x3 >= 0.5
  QpProblem p = smallProblem(4, 4);
  p.H().setZero();
  p.H().diagonal() << 2, 2, 2, 2;
  p.g() << -4, -4, 0, 2;
  p.C() << 1, 1, 0, 0, 1, 0, -1, 0, 2, 2, 0, 0, 0, 0, 0, 1;
  p.lower()[0] = p.upper()[0] = 1.0;
  p.lower()[1] = p.upper()[1] = 3.0;
  p.lower()[2] = p.upper()[2] = 2.0;
  p.lower()[3] = 0.5;
  // KKT by hand: x3 = 0.5; x0 + x1 = 1, x0 - x2 = 3 with x1 = 1 - x0, x2 = x0 - 3:
  // d/dx0 [(x0-2)^2 + (-1-x0)^2 + (x0-3)^2] = 0 -> 3 x0 = 4 -> x0 = 4/3.
  const Eigen::Vector4d expect(4.0 / 3.0, -1.0 / 3.0, -5.0 / 3.0, 0.5);
  OwnActiveSetSolver own(qs, 4, 4, 0);
  VecX x = VecX::Zero(4);
  const QpResult r = own.solve(p, x);
  ASSERT_EQ(r.status, QpStatus::kOptimal);
  EXPECT_LT((x - expect).cwiseAbs().maxCoeff(), 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.C().row(i).dot(x), p.lower()[i], 1e-13) << i;
  IpoptQpSolver ipopt(qs, 4);
  VecX xi = VecX::Zero(4);
  ASSERT_EQ(ipopt.solve(p, xi).status, QpStatus::kOptimal);
  EXPECT_LT((x - xi).cwiseAbs().maxCoeff(), 1e-6);
  // a violated equality that the active ones contradict: infeasible, finite x
  p.lower()[2] = p.upper()[2] = 2.5;
  VecX xb = VecX::Zero(4);
  EXPECT_EQ(own.solve(p, xb).status, QpStatus::kInfeasible);
  EXPECT_TRUE(xb.allFinite());
}

TEST(QpSolver, InfeasibleAndDegenerateGiveClearStatusNeverNaN) {
  QpSettings qs;
  qs.max_iterations = 60;
  // crossed bounds
  QpProblem a = smallProblem(2, 1);
  a.H().setIdentity();
  a.C() << 1, 1;
  a.lower()[0] = 2.0;
  a.upper()[0] = 1.0;
  // rows that contradict each other: x0 >= 1 and x0 <= 0
  QpProblem b = smallProblem(2, 2);
  b.H().setIdentity();
  b.C() << 1, 0, 1, 0;
  b.lower()[0] = 1.0;
  b.upper()[1] = 0.0;
  for (QpSolverKind kind : {QpSolverKind::kOwn, QpSolverKind::kAlglib, QpSolverKind::kIpopt, QpSolverKind::kOwnActiveSet}) {
    for (const QpProblem* p : {&a, &b}) {
      auto solver = makeQpSolver(kind, qs, 2, 2, 0);
      VecX x = VecX::Zero(2);
      const QpResult r = solver->solve(*p, x);
      EXPECT_NE(r.status, QpStatus::kOptimal) << qpSolverKindName(kind);
      EXPECT_TRUE(x.allFinite()) << qpSolverKindName(kind);
      EXPECT_TRUE(std::isfinite(r.objective));
      if (kind != QpSolverKind::kAlglib) {
        EXPECT_EQ(r.status, QpStatus::kInfeasible) << qpSolverKindName(kind);
      }
    }
  }
  // unbounded below (zero Hessian, linear cost, no rows): the own solver stops with a status
  QpProblem c = smallProblem(2, 0);
  c.g() << 1.0, 0.0;
  OwnIpmSolver own(qs, 2, 0, 0);
  VecX x = VecX::Zero(2);
  const QpResult rc = own.solve(c, x);
  EXPECT_NE(rc.status, QpStatus::kOptimal);
  EXPECT_TRUE(x.allFinite());
  OwnActiveSetSolver as(qs, 2, 0, 0);
  x.setConstant(3.0);
  EXPECT_EQ(as.solve(c, x).status, QpStatus::kNumericalError);  // H = 0 is not positive definite
  EXPECT_TRUE(x.allFinite());
  // NaN data
  QpProblem d = smallProblem(2, 1);
  d.H().setIdentity();
  d.g() << std::nan(""), 0.0;
  d.C() << 1, 0;
  d.upper()[0] = 1.0;
  for (QpSolverKind kind : {QpSolverKind::kOwn, QpSolverKind::kAlglib, QpSolverKind::kIpopt, QpSolverKind::kOwnActiveSet}) {
    auto solver = makeQpSolver(kind, qs, 2, 1, 0);
    VecX xd = VecX::Zero(2);
    EXPECT_EQ(solver->solve(d, xd).status, QpStatus::kInvalidProblem) << qpSolverKindName(kind);
    EXPECT_TRUE(xd.allFinite());
  }
  EXPECT_STREQ(qpStatusName(QpStatus::kInfeasible), "infeasible");
  EXPECT_EQ(parseQpSolverKind("alglib"), QpSolverKind::kAlglib);
  EXPECT_EQ(parseQpSolverKind("own_active_set"), QpSolverKind::kOwnActiveSet);
  EXPECT_STREQ(qpSolverKindName(QpSolverKind::kOwnActiveSet), "own_active_set");
  EXPECT_THROW(parseQpSolverKind("qpoases"), Error);
}

}  // namespace
}  // namespace locoman
