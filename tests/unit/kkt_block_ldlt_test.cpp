// The pose NLP's KKT solver (pose/kkt_block_ldlt.hpp): solutions and inertia
// against Eigen's dense eigen-decomposition on random block-diagonal
// indefinite systems with slack-like leaves, Ipopt's KKT structure (slacks,
// inequality rows, equality rows), forced 2x2 pivots, singular
// systems, MA27's entry conventions (mirrored and duplicate entries summed),
// workspace codes, and, through Ipopt, the same poses as MUMPS.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "locoman/config/robot_config.hpp"
#include "locoman/pose/kkt_block_ldlt.hpp"
#include "locoman/pose/pose_optimizer.hpp"

using namespace locoman;
using kkt::FactorInfo;
using kkt::KktSolver;

namespace {

/// A symmetric matrix as triplets (lower triangle) and as a dense matrix.
struct Sym {
  int n = 0;
  std::vector<int> r, c;
  std::vector<double> v;
  Eigen::MatrixXd dense;
  explicit Sym(int size) : n(size), dense(Eigen::MatrixXd::Zero(size, size)) {}
  void add(int i, int j, double x) {
    r.push_back(std::max(i, j));
    c.push_back(std::min(i, j));
    v.push_back(x);
    dense(i, j) += x;
    if (i != j) dense(j, i) += x;
  }
};

int negativeEigenvalues(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  int neg = 0;
  for (int i = 0; i < m.rows(); ++i) neg += es.eigenvalues()[i] < 0.0 ? 1 : 0;
  return neg;
}

double relativeResidual(const Sym& s, KktSolver& solver, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd b(s.n);
  for (int i = 0; i < s.n; ++i) b[i] = g(rng);
  std::vector<double> x(b.data(), b.data() + s.n);
  solver.solve(x);
  const Eigen::Map<Eigen::VectorXd> xv(x.data(), s.n);
  return (s.dense * xv - b).norm() / b.norm();
}

/// `blocks` independent dense blocks of `size` with `neg` negative eigenvalues
/// each (Q diag Q^T), every block with `leaves` slack-like nodes hanging off it.
Sym randomBlocks(std::mt19937& rng, int blocks, int size, int neg, int leaves) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> mag(0.1, 10.0);
  const int per = size + leaves;
  Sym s(blocks * per);
  for (int b = 0; b < blocks; ++b) {
    const Eigen::MatrixXd q = Eigen::MatrixXd::NullaryExpr(size, size, [&] { return g(rng); }).householderQr().householderQ();
    Eigen::VectorXd d(size);
    for (int i = 0; i < size; ++i) d[i] = (i < neg ? -1.0 : 1.0) * mag(rng);
    const Eigen::MatrixXd m = q * d.asDiagonal() * q.transpose();
    const int o = b * per;
    for (int j = 0; j < size; ++j)
      for (int i = j; i < size; ++i) s.add(o + i, o + j, m(i, j));
    for (int l = 0; l < leaves; ++l) {
      const int node = o + size + l;
      s.add(node, node, mag(rng));               // Sigma_s + delta_s > 0
      s.add(node, o + (l % size), -1.0);          // -I to its constraint row
    }
  }
  return s;
}

TEST(KktBlockLdlt, RandomIndefiniteBlocksSolveWithTheRightInertia) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int size = 1 + trial % 9 * 6, neg = trial % (size + 1), leaves = trial % 4;
    const Sym s = randomBlocks(rng, 1 + trial % 5, size, neg, leaves);
    KktSolver solver(s.n, s.r, s.c);
    const FactorInfo f = solver.factor(s.v);
    ASSERT_EQ(f.status, 0) << "trial " << trial;
    EXPECT_EQ(f.rank, s.n);
    EXPECT_EQ(f.negative_eigenvalues, negativeEigenvalues(s.dense)) << "trial " << trial;
    // One dense block per block (a 1 x 1 one is a single pivot of the independent set instead).
    EXPECT_EQ(f.blocks, size > 1 ? 1 + trial % 5 : 0);
    EXPECT_EQ(f.leaf_pivots, (1 + trial % 5) * leaves) << "every slack is eliminated as a leaf";
    EXPECT_LT(relativeResidual(s, solver, rng), 1e-10) << "trial " << trial;
  }
}

TEST(KktBlockLdlt, SaddlePointNeedsTwoByTwoPivots) {
  // [H J^T; J 0] with a zero (2,2) block: no 1x1 pivot order exists for the
  // constraint rows; inertia (n, m, 0) for H positive definite.
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  const int nx = 6, m = 4;
  Sym s(nx + m);
  for (int i = 0; i < nx; ++i) s.add(i, i, 1e-3);  // tiny diagonal: Bunch-Kaufman must pivot off it
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < nx; ++j) s.add(nx + i, j, g(rng));
  KktSolver solver(s.n, s.r, s.c);
  const FactorInfo f = solver.factor(s.v);
  ASSERT_EQ(f.status, 0);
  EXPECT_EQ(f.negative_eigenvalues, m);
  EXPECT_EQ(f.negative_eigenvalues, negativeEigenvalues(s.dense));
  EXPECT_LT(relativeResidual(s, solver, rng), 1e-10);
}

TEST(KktBlockLdlt, DependentConstraintRowsAreReportedSingular) {
  const int nx = 3;
  Sym s(nx + 2);
  for (int i = 0; i < nx; ++i) s.add(i, i, 2.0);
  for (int j = 0; j < nx; ++j) {
    s.add(nx, j, 1.0 + j);
    s.add(nx + 1, j, 2.0 + 2.0 * j);  // twice the first row
  }
  KktSolver solver(s.n, s.r, s.c);
  const FactorInfo f = solver.factor(s.v);
  EXPECT_EQ(f.status, 3);
  EXPECT_EQ(f.rank, s.n - 1);
  // A regularised one (Ipopt's delta_c) is regular again.
  Sym reg = s;
  reg.add(nx, nx, -1e-8);
  reg.add(nx + 1, nx + 1, -1e-8);
  KktSolver solver2(reg.n, reg.r, reg.c);
  EXPECT_EQ(solver2.factor(reg.v).status, 0);
}

TEST(KktBlockLdlt, MirroredAndDuplicateEntriesAreSummed) {
  // (0,1) given as (0,1) and (1,0), and the diagonal (0,0) twice: MA27's convention.
  KktSolver solver(2, {0, 0, 0, 1, 1}, {0, 0, 1, 0, 1});
  ASSERT_EQ(solver.factor({1.0, 2.0, 0.5, 0.5, -4.0}).status, 0);  // [[3, 1], [1, -4]]
  std::vector<double> b{4.0, -3.0};                                // x = [1, 1]
  solver.solve(b);
  EXPECT_NEAR(b[0], 1.0, 1e-14);
  EXPECT_NEAR(b[1], 1.0, 1e-14);
}

TEST(KktBlockLdlt, WorkspaceTooSmallNamesTheSizeNeeded) {
  std::mt19937 rng(1);
  const Sym s = randomBlocks(rng, 2, 5, 2, 1);
  std::vector<int> irn(s.r.size()), icn(s.c.size());
  for (std::size_t t = 0; t < irn.size(); ++t) {
    irn[t] = s.r[t] + 1;
    icn[t] = s.c[t] + 1;
  }
  std::int64_t reals = 0, ints = 0;
  int blocks = 0;
  kkt::analyseSizes(s.n, static_cast<int>(irn.size()), irn.data(), icn.data(), reals, ints, blocks);
  EXPECT_EQ(blocks, 2);
  std::vector<double> a(static_cast<std::size_t>(reals));
  std::vector<int> iw(static_cast<std::size_t>(ints));
  std::copy(s.v.begin(), s.v.end(), a.begin());
  FactorInfo f = kkt::factor(s.n, static_cast<int>(irn.size()), irn.data(), icn.data(), a.data(), 10, iw.data(),
                             static_cast<std::int64_t>(iw.size()), 1e-8);
  EXPECT_EQ(f.status, -4);
  EXPECT_GT(f.required_reals, 10);
  EXPECT_LE(f.required_reals, reals);
  f = kkt::factor(s.n, static_cast<int>(irn.size()), irn.data(), icn.data(), a.data(),
                  static_cast<std::int64_t>(a.size()), iw.data(), 3, 1e-8);
  EXPECT_EQ(f.status, -3);
  EXPECT_LE(f.required_integers, ints);
  f = kkt::factor(s.n, static_cast<int>(irn.size()), irn.data(), icn.data(), a.data(),
                  static_cast<std::int64_t>(a.size()), iw.data(), static_cast<std::int64_t>(iw.size()), 1e-8);
  EXPECT_EQ(f.status, 0);
}

TEST(KktBlockLdlt, TinySlackPivotFailsThePivotTestAndStaysDense) {
  // A slack diagonal of 1e-12 against its -1 coupling fails |a_ii| >= u |a_ij|
  // (u = 1e-8): it goes to the dense stage, and the answer is still right.
  Sym s(4);
  s.add(0, 0, 4.0);  // nodes 0-2: a dense triangle (no leaves)
  s.add(1, 0, 1.0);
  s.add(1, 1, 0.0);
  s.add(2, 0, 0.5);
  s.add(2, 1, 2.0);
  s.add(2, 2, -1.0);
  s.add(3, 3, 1e-12);  // node 3: the slack
  s.add(3, 1, -1.0);
  KktSolver solver(s.n, s.r, s.c);
  const FactorInfo f = solver.factor(s.v, 1e-8);
  ASSERT_EQ(f.status, 0);
  EXPECT_EQ(f.leaf_pivots, 0);
  EXPECT_EQ(f.negative_eigenvalues, negativeEigenvalues(s.dense));
  std::mt19937 rng(5);
  EXPECT_LT(relativeResidual(s, solver, rng), 1e-9);
}

TEST(KktBlockLdlt, KktStructureEliminatesSlacksAndInequalityRowsBeforeTheDenseRest) {
  // Ipopt's augmented system for one knot: [W + Sx, 0, Jc^T, Jd^T; 0, Ss, 0, -I; Jc, 0, -dc, 0; Jd, -I, 0, -dd],
  // W indefinite (nonconvex rotations). The slacks go as leaves, the inequality rows as the
  // independent set, and only the variables and the equality rows stay dense.
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> sigma(1e-6, 1e3);
  const int nx = 10, nc = 7, nd = 24, knots = 3;
  const int per = nx + nd + nc + nd;
  Sym s(knots * per);
  for (int k = 0; k < knots; ++k) {
    const int x0 = k * per, s0 = x0 + nx, c0 = s0 + nd, d0 = c0 + nc;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j <= i; ++j) s.add(x0 + i, x0 + j, i == j ? g(rng) + 2.0 : 0.3 * g(rng));
    for (int r = 0; r < nc; ++r)
      for (int j = 0; j < nx; ++j)
        if ((r + j) % 3 != 0) s.add(c0 + r, x0 + j, g(rng));
    for (int r = 0; r < nd; ++r) {
      s.add(s0 + r, s0 + r, sigma(rng));  // Sigma_s = z / s
      s.add(d0 + r, s0 + r, -1.0);
      for (int j = 0; j < nx; ++j)
        if ((r * 7 + j) % 4 == 0) s.add(d0 + r, x0 + j, g(rng));
    }
  }
  KktSolver solver(s.n, s.r, s.c);
  const FactorInfo f = solver.factor(s.v);
  ASSERT_EQ(f.status, 0);
  EXPECT_EQ(f.negative_eigenvalues, negativeEigenvalues(s.dense));
  EXPECT_EQ(f.leaf_pivots, knots * nd);
  EXPECT_EQ(f.set_pivots, knots * nd);
  EXPECT_EQ(f.blocks, knots);
  EXPECT_EQ(f.max_block, nx + nc);
  std::mt19937 rng2(12);
  EXPECT_LT(relativeResidual(s, solver, rng2), 1e-9);
}

// --- through Ipopt

const RobotModel& model() {
  static const RobotModel m(loadRobotConfig("config/robot/aliengo.yaml"));
  return m;
}

PoseInput liftInput(double z0) {
  PoseInput in;
  in.num_knots = 10;
  in.com_offset_legs_body_m = Vec3(0.002, 0.0, -0.04);
  for (int k = 0; k < in.num_knots; ++k) {
    PoseKnotInput& c = in.knots[k];
    c.gripper_target_m = Vec3(0.55, 0.0, z0 + 0.01 * k);
    c.force_n = Vec3(0.0, 0.0, 3.0 * 9.81);
    c.com_height_ref_m = 0.34;
  }
  return in;
}

TEST(KktBlockLdlt, IpoptGivesTheSamePosesAsWithMumps) {
  PoseConfig cfg = loadPoseConfig("config/controller/pose.yaml");
  cfg.solver.linear_solver = PoseLinearSolver::kBlockLdlt;
  PoseOptimizer ours(model(), cfg);
  cfg.solver.linear_solver = PoseLinearSolver::kMumps;
  PoseOptimizer mumps(model(), cfg);
  double max_p = 0.0, max_a = 0.0;
  for (int cycle = 0; cycle < 8; ++cycle) {
    PoseInput in = liftInput(0.004 * cycle);
    if (cycle >= 4) {  // a frame post beside the arm: collision rows, their slacks and multipliers
      in.num_obstacles = 1;
      in.obstacles[0] = {0.45, 0.12, 0.04};
    }
    const PosePlan& a = ours.solve(in);
    const PosePlan& b = mumps.solve(in);
    ASSERT_TRUE(poseStatusGood(a.status) && poseStatusGood(b.status)) << cycle;
    for (int k = 0; k < in.num_knots; ++k) {
      max_p = std::max(max_p, (a.knots[k].com_position_m - b.knots[k].com_position_m).cwiseAbs().maxCoeff());
      max_a = std::max({max_a, (a.knots[k].rpy_rad - b.knots[k].rpy_rad).cwiseAbs().maxCoeff(),
                        std::abs(a.knots[k].arm_q_rad - b.knots[k].arm_q_rad)});
    }
  }
  // Both solve the same NLP to tol 1e-8: the poses agree far inside the paper's 1 mm / 1 mrad.
  EXPECT_LT(max_p, 1e-6);
  EXPECT_LT(max_a, 1e-6);
  std::printf("[ info     ] block LDL^T vs MUMPS over 8 cycles: max |dp| %.2e m, max |dangle| %.2e rad\n", max_p,
              max_a);
}

}  // namespace
