// Convex MPC: SRB model and exact discretisation, condensed QP physics
// (standing forces, swing feet, the manipulation force, friction), failure
// handling, strict config loading and no heap allocation in solve().

#include <gtest/gtest.h>

#include <cmath>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/mpc/condensed_qp.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/mpc/srb_model.hpp"
#include "support/alloc_counter.hpp"
#include "unit/mpc_test_problems.hpp"

namespace locoman {
namespace {

const RobotModel& model() {
  static const RobotModel m(loadRobotConfig("config/robot/aliengo.yaml"));
  return m;
}

MpcConfig config() { return loadMpcConfig("config/controller/mpc.yaml"); }

/// Robot standing at the reference, all feet under the hips.
MpcInput standingInput(const MpcConfig& cfg, double yaw = 0.0) {
  MpcInput in;
  in.state.position_m = Vec3(0.0, 0.0, 0.38);
  in.state.rpy_rad = Vec3(0.0, 0.0, yaw);
  BasePose pose;
  pose.position_m = in.state.position_m;
  pose.rpy_rad = in.state.rpy_rad;
  auto feet = model().hipPositionsWorld(pose);
  for (auto& f : feet) f.z() = 0.0;
  in.setFeetConstant(feet);
  for (int k = 0; k < cfg.horizon; ++k) {
    in.reference[k] = in.state;
    in.contact[k] = {true, true, true, true};
  }
  return in;
}

Vec3 totalForce(const MpcOutput& out, int k) {
  Vec3 f = Vec3::Zero();
  for (int leg = 0; leg < kNumLegs; ++leg) f += out.force_world_n[k][leg];
  return f;
}

// ---------------- SRB model ----------------

SrbVec continuousRhs(const SrbMatA& A, const SrbMatBw& Bw, const SrbVec& x, const Wrench& w) { return A * x + Bw * w; }

TEST(SrbModel, ExactZohMatchesPadeAndRk4) {
  const double yaw = 0.7, dt = 0.05;
  const SrbMatA A = srbContinuousA(yaw);
  const SrbMatBw Bw = srbContinuousBw(yaw, model().bodyInertia(), model().totalMass());
  SrbMatA Ad;
  SrbMatBw Bd;
  srbDiscretize(A, Bw, dt, Ad, Bd);
  // (1) the general matrix exponential of the augmented matrix
  MatX Ad2, Bd2;
  zohByMatrixExponential(A, Bw, dt, Ad2, Bd2);
  EXPECT_LT((Ad - Ad2).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((Bd - Bd2).cwiseAbs().maxCoeff(), 1e-12);
  // (2) fine RK4 integration of the continuous model with a constant wrench
  SrbVec x0;
  x0 << 0.1, -0.05, 0.7, 0.2, -0.1, 0.38, 0.5, -0.3, 0.8, 0.4, 0.1, -0.2, model().gravity();
  Wrench w;
  w << 3.0, -2.0, 1.5, 10.0, -5.0, 240.0;
  SrbVec x = x0;
  const int steps = 2000;
  const double h = dt / steps;
  for (int i = 0; i < steps; ++i) {
    const SrbVec k1 = continuousRhs(A, Bw, x, w);
    const SrbVec k2 = continuousRhs(A, Bw, x + 0.5 * h * k1, w);
    const SrbVec k3 = continuousRhs(A, Bw, x + 0.5 * h * k2, w);
    const SrbVec k4 = continuousRhs(A, Bw, x + h * k3, w);
    x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  const SrbVec xd = Ad * x0 + Bd * w;
  EXPECT_LT((xd - x).cwiseAbs().maxCoeff(), 1e-10);
  // gravity alone: free fall over dt
  SrbVec xg = SrbVec::Zero();
  xg[SrbIndex::kGravity] = model().gravity();
  const SrbVec xf = Ad * xg;
  EXPECT_NEAR(xf[SrbIndex::kVel + 2], -model().gravity() * dt, 1e-12);
  EXPECT_NEAR(xf[SrbIndex::kPos + 2], -0.5 * model().gravity() * dt * dt, 1e-12);
}

TEST(SrbModel, MatrixExponentialOfRotationGenerator) {
  const Vec3 axis(0.3, -0.4, 0.5);
  const MatX E = matrixExponential(skew(axis));
  const Mat3 R = Eigen::AngleAxisd(axis.norm(), axis.normalized()).toRotationMatrix();
  EXPECT_LT((E - R).cwiseAbs().maxCoeff(), 1e-12);
  // a large-norm matrix exercises the scaling and squaring
  const MatX E2 = matrixExponential(skew(10.0 * axis));
  const Mat3 R2 = Eigen::AngleAxisd(10.0 * axis.norm(), axis.normalized()).toRotationMatrix();
  EXPECT_LT((E2 - R2).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(SrbModel, InertiaIsYawRotatedAndSparseProductsMatchDense) {
  const double yaw = 1.1;
  const SrbMatBw Bw = srbContinuousBw(yaw, model().bodyInertia(), model().totalMass());
  const Mat3 Rz = rotZ(yaw);
  const Mat3 Iw = Rz * model().bodyInertia() * Rz.transpose();
  EXPECT_LT((Bw.block<3, 3>(SrbIndex::kOmega, 0) * Iw - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(Bw(SrbIndex::kVel, 3), 1.0 / model().totalMass(), 1e-15);
  SrbMatA Ad;
  SrbMatBw Bd;
  srbDiscretize(srbContinuousA(yaw), Bw, 0.05, Ad, Bd);
  Eigen::Matrix<double, kSrbStates, 6> M = Eigen::Matrix<double, kSrbStates, 6>::Random();
  EXPECT_LT((srbAdTimes<6>(Ad, M) - Ad * M).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((srbAdTransposeTimes<6>(Ad, M) - Ad.transpose() * M).cwiseAbs().maxCoeff(), 1e-14);
  // the lever-arm map: [r x f; f]
  const Vec3 r(0.2, -0.1, -0.38), f(5.0, -3.0, 60.0);
  const Wrench wr = forceToWrench(r) * f;
  EXPECT_LT((wr.head<3>() - r.cross(f)).norm(), 1e-12);
  EXPECT_LT((wr.tail<3>() - f).norm(), 1e-12);
}

// ---------------- condensed QP / ConvexMpc ----------------

/// The shipped weights with a negligible force penalty: the physics checks.
MpcConfig physicsConfig() {
  MpcConfig c = config();
  c.force_weight = 1e-8;
  return c;
}

TEST(ConvexMpc, StandingForcesCarryTheWeight) {
  const MpcConfig cfg = physicsConfig();
  ConvexMpc mpc(model(), cfg);
  MpcOutput out;
  ASSERT_TRUE(mpc.solve(standingInput(cfg), out));
  const double mg = model().totalMass() * model().gravity();
  for (int k = 0; k < cfg.horizon; ++k) {
    const Vec3 f = totalForce(out, k);
    EXPECT_NEAR(f.z(), mg, 0.01 * mg) << "step " << k;
    EXPECT_NEAR(f.x(), 0.0, 0.5);
    EXPECT_NEAR(f.y(), 0.0, 0.5);
  }
  // the predicted height stays at the reference
  for (int k = 0; k < cfg.horizon; ++k) EXPECT_NEAR(out.predicted[k].position_m.z(), 0.38, 1e-3);
  EXPECT_EQ(out.stance_variables, 3 * 4 * cfg.horizon);
  EXPECT_FALSE(out.reused_previous);
  EXPECT_EQ(mpc.diagnostics().solves, 1u);
  EXPECT_EQ(mpc.diagnostics().failures, 0u);
}

TEST(ConvexMpc, ShippedForceWeightTradesTheHorizonTail) {
  // With alpha = 4e-5 (Cheetah) on a 24 kg robot the force penalty is felt:
  // the tail of the horizon carries less than m g and the first steps a
  // little more. The applied (first) step stays within 10 % of m g.
  const MpcConfig cfg = config();
  ConvexMpc mpc(model(), cfg);
  MpcOutput out;
  ASSERT_TRUE(mpc.solve(standingInput(cfg), out));
  const double mg = model().totalMass() * model().gravity();
  EXPECT_NEAR(totalForce(out, 0).z(), mg, 0.1 * mg);
  EXPECT_LT(totalForce(out, cfg.horizon - 1).z(), totalForce(out, 0).z());
}

TEST(ConvexMpc, CostEqualsEqCostOfThePrediction) {
  const MpcConfig cfg = config();
  test::MpcScenarioOptions opt;
  opt.heavy_load = true;
  const MpcInput in = test::makeMpcScenario(model(), cfg, 7, opt);
  ConvexMpc mpc(model(), cfg);
  MpcOutput out;
  ASSERT_TRUE(mpc.solve(in, out));
  // eq:cost recomputed from the predicted trajectory and the forces
  double cost = 0.0;
  double yaw_prev = in.state.rpy_rad.z();
  for (int k = 0; k < cfg.horizon; ++k) {
    const MpcState& p = out.predicted[k];
    const MpcState& r = in.reference[k];
    const double yaw_ref = yaw_prev + wrapAngle(r.rpy_rad.z() - yaw_prev);
    yaw_prev = yaw_ref;
    Eigen::Matrix<double, 12, 1> e;
    e << p.rpy_rad - Vec3(r.rpy_rad.x(), r.rpy_rad.y(), yaw_ref), p.position_m - r.position_m,
        p.omega_world_radps - r.omega_world_radps, p.velocity_world_mps - r.velocity_world_mps;
    for (int i = 0; i < 12; ++i) cost += cfg.state_weights[i] * e[i] * e[i];
    for (int leg = 0; leg < kNumLegs; ++leg) cost += cfg.force_weight * out.force_world_n[k][leg].squaredNorm();
  }
  EXPECT_NEAR(out.cost, cost, 1e-7 * std::max(1.0, cost));
}

TEST(ConvexMpc, SwingFeetHaveNoVariablesAndZeroForce) {
  const MpcConfig cfg = physicsConfig();
  MpcInput in = standingInput(cfg);
  for (int k = 0; k < cfg.horizon; ++k) {
    const bool a = (k / 3) % 2 == 0;
    in.contact[k] = {a, !a, !a, a};
  }
  ConvexMpc mpc(model(), cfg);
  MpcOutput out;
  ASSERT_TRUE(mpc.solve(in, out));
  EXPECT_EQ(out.stance_variables, 3 * 2 * cfg.horizon);
  const double mg = model().totalMass() * model().gravity();
  for (int k = 0; k < cfg.horizon; ++k) {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      if (!in.contact[k][leg]) {
        EXPECT_EQ(out.force_world_n[k][leg], Vec3::Zero()) << k << " " << leg;
      }
    }
    EXPECT_NEAR(totalForce(out, k).z(), mg, 0.05 * mg);
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!in.contact[0][leg]) {
      EXPECT_EQ(out.foot_force_world_n[leg], Vec3::Zero());
    }
  }
  // a flight step (no foot down) gives an empty stage and zero forces
  in.contact[4] = {false, false, false, false};
  ASSERT_TRUE(mpc.solve(in, out));
  EXPECT_EQ(totalForce(out, 4), Vec3::Zero());
}

TEST(ConvexMpc, ManipulationForceShiftsStanceForcesByMinusFm) {
  const MpcConfig cfg = physicsConfig();
  const MpcInput base = standingInput(cfg);
  ConvexMpc mpc(model(), cfg);
  MpcOutput out_base, out_fm;
  ASSERT_TRUE(mpc.solve(base, out_base));
  MpcInput in = base;
  in.has_manipulation_force = true;
  const Vec3 f_m(15.0, -10.0, -80.0);  // an 8 kg object, pulled forward-right
  for (int k = 0; k < cfg.horizon; ++k) {
    in.manipulation_force_world_n[k] = f_m;
    BasePose pose;
    pose.position_m = in.reference[k].position_m;
    in.gripper_position_world_m[k] = model().gripperPositionWorld(pose, 0.4);
  }
  ASSERT_TRUE(mpc.solve(in, out_fm));
  for (int k = 0; k < cfg.horizon; ++k) {
    const Vec3 shift = totalForce(out_fm, k) - totalForce(out_base, k);
    EXPECT_NEAR(shift.x(), -f_m.x(), 0.03 * f_m.norm()) << "step " << k;
    EXPECT_NEAR(shift.y(), -f_m.y(), 0.03 * f_m.norm());
    EXPECT_NEAR(shift.z(), -f_m.z(), 0.03 * f_m.norm());
  }
  // the moment r_m x f_m of a load ahead of the trunk moves force to the front feet
  const double front = out_fm.foot_force_world_n[0].z() + out_fm.foot_force_world_n[1].z();
  const double rear = out_fm.foot_force_world_n[2].z() + out_fm.foot_force_world_n[3].z();
  const double front0 = out_base.foot_force_world_n[0].z() + out_base.foot_force_world_n[1].z();
  const double rear0 = out_base.foot_force_world_n[2].z() + out_base.foot_force_world_n[3].z();
  EXPECT_GT(front - front0, rear - rear0 + 20.0);
  // the baseline (no f_m) would sag under the same load: its plan has not the support
  EXPECT_LT(totalForce(out_base, 0).z(), totalForce(out_fm, 0).z() - 70.0);
}

TEST(ConvexMpc, FrictionPyramidAndForceBoundsHold) {
  MpcConfig cfg = config();
  cfg.mu = 0.35;
  int active_friction = 0;
  for (unsigned seed = 0; seed < 12; ++seed) {
    test::MpcScenarioOptions opt;
    opt.stance_feet = seed % 2 ? 2 : 4;
    opt.heavy_load = seed % 3 == 0;
    opt.severity = 2.0;
    const MpcInput in = test::makeMpcScenario(model(), cfg, 90 + seed, opt);
    ConvexMpc mpc(model(), cfg);
    MpcOutput out;
    ASSERT_TRUE(mpc.solve(in, out)) << seed;
    for (int k = 0; k < cfg.horizon; ++k)
      for (int leg = 0; leg < kNumLegs; ++leg) {
        if (!in.contact[k][leg]) continue;
        const Vec3& f = out.force_world_n[k][leg];
        EXPECT_LE(std::abs(f.x()), cfg.mu * f.z() + 1e-6);
        EXPECT_LE(std::abs(f.y()), cfg.mu * f.z() + 1e-6);
        EXPECT_GE(f.z(), cfg.fz_min_n - 1e-6);
        EXPECT_LE(f.z(), cfg.fz_max_n + 1e-6);
        if (f.z() > 1.0 && (std::abs(std::abs(f.x()) - cfg.mu * f.z()) < 1e-3 ||
                            std::abs(std::abs(f.y()) - cfg.mu * f.z()) < 1e-3))
          ++active_friction;
      }
  }
  EXPECT_GT(active_friction, 5);  // the cone binds in these disturbed problems
}

TEST(ConvexMpc, YawWrapsAcrossPi) {
  // The same standing problem at yaw +pi-0.01 with references at -pi+0.01
  // (the same heading 0.02 rad further) gives a small yaw correction, not 2 pi.
  const MpcConfig cfg = config();
  MpcInput in = standingInput(cfg, M_PI - 0.01);
  for (int k = 0; k < cfg.horizon; ++k) in.reference[k].rpy_rad.z() = -M_PI + 0.01;
  ConvexMpc mpc(model(), cfg);
  MpcOutput out;
  ASSERT_TRUE(mpc.solve(in, out));
  const double dyaw = out.predicted[cfg.horizon - 1].rpy_rad.z() - (M_PI - 0.01);
  EXPECT_GT(dyaw, 0.0);
  EXPECT_LT(dyaw, 0.05);
}

TEST(ConvexMpc, FailedSolveReusesShiftedPreviousPlanAndCounts) {
  const MpcConfig cfg = config();
  ConvexMpc mpc(model(), cfg);
  MpcInput in = standingInput(cfg);
  in.reference[0].position_m.x() = 0.05;  // make the plan differ per step
  MpcOutput good;
  ASSERT_TRUE(mpc.solve(in, good));
  MpcInput bad = in;
  bad.state.velocity_world_mps.x() = std::nan("");
  MpcOutput out;
  EXPECT_FALSE(mpc.solve(bad, out));
  EXPECT_TRUE(out.reused_previous);
  EXPECT_EQ(out.status, QpStatus::kInvalidProblem);
  for (int k = 0; k + 1 < cfg.horizon; ++k)
    for (int leg = 0; leg < kNumLegs; ++leg)
      EXPECT_EQ(out.force_world_n[k][leg], good.force_world_n[k + 1][leg]);
  EXPECT_EQ(mpc.diagnostics().failures, 1u);
  EXPECT_EQ(mpc.diagnostics().consecutive_failures, 1u);
  EXPECT_EQ(mpc.diagnostics().last_status, static_cast<int>(QpStatus::kInvalidProblem));
  // a second failure shifts again; a swing foot in the new schedule gets zero
  bad.contact[0][1] = false;
  EXPECT_FALSE(mpc.solve(bad, out));
  EXPECT_EQ(out.foot_force_world_n[1], Vec3::Zero());
  EXPECT_EQ(out.foot_force_world_n[0], good.force_world_n[2][0]);
  EXPECT_EQ(mpc.diagnostics().consecutive_failures, 2u);
  // recovery
  EXPECT_TRUE(mpc.solve(in, out));
  EXPECT_EQ(mpc.diagnostics().consecutive_failures, 0u);
  EXPECT_EQ(mpc.diagnostics().failures, 2u);
  EXPECT_EQ(mpc.diagnostics().solves, 4u);
}

TEST(ConvexMpc, IterationCapIsAFailureWithFiniteOutput) {
  MpcConfig cfg = config();
  // the interior point: its cap is max_iterations itself (the active set's
  // cap adds one change per one-sided constraint, see qp_solver_test)
  cfg.solver = QpSolverKind::kOwn;
  cfg.max_iterations = 2;
  ConvexMpc mpc(model(), cfg);
  test::MpcScenarioOptions opt;
  opt.severity = 2.0;
  MpcOutput out;
  EXPECT_FALSE(mpc.solve(test::makeMpcScenario(model(), cfg, 3, opt), out));
  EXPECT_EQ(out.status, QpStatus::kIterationLimit);
  EXPECT_TRUE(out.reused_previous);
  for (int k = 0; k < cfg.horizon; ++k)
    for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_TRUE(out.force_world_n[k][leg].allFinite());
  EXPECT_EQ(mpc.diagnostics().failures, 1u);
  EXPECT_EQ(mpc.diagnostics().last_status, static_cast<int>(QpStatus::kIterationLimit));
}

class ConvexMpcOwnSolvers : public ::testing::TestWithParam<QpSolverKind> {};

TEST_P(ConvexMpcOwnSolvers, SolveAllocatesNothing) {
  MpcConfig cfg = config();
  cfg.solver = GetParam();
  ConvexMpc mpc(model(), cfg);
  MpcOutput out;
  std::vector<MpcInput> inputs;
  for (unsigned s = 0; s < 6; ++s) {
    test::MpcScenarioOptions opt;
    opt.stance_feet = s % 2 ? 2 : 4;
    opt.heavy_load = s % 3 == 0;
    inputs.push_back(test::makeMpcScenario(model(), cfg, 40 + s, opt));
  }
  mpc.solve(inputs[0], out);  // warm-up
  const long before = test::allocationCount();
  for (int rep = 0; rep < 3; ++rep)
    for (const MpcInput& in : inputs) EXPECT_TRUE(mpc.solve(in, out));
  MpcInput bad = inputs[0];
  bad.state.position_m.z() = std::nan("");
  EXPECT_FALSE(mpc.solve(bad, out));
  EXPECT_EQ(test::allocationCount() - before, 0);
}

TEST_P(ConvexMpcOwnSolvers, DeterministicBitForBit) {
  MpcConfig cfg = config();
  cfg.solver = GetParam();
  test::MpcScenarioOptions opt;
  opt.heavy_load = true;
  opt.stance_feet = 2;
  const MpcInput in = test::makeMpcScenario(model(), cfg, 11, opt);
  ConvexMpc a(model(), cfg), b(model(), cfg);
  MpcOutput oa, ob;
  ASSERT_TRUE(a.solve(in, oa));
  ASSERT_TRUE(b.solve(test::makeMpcScenario(model(), cfg, 5, opt), ob));
  ASSERT_TRUE(b.solve(in, ob));
  for (int k = 0; k < cfg.horizon; ++k)
    for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(oa.force_world_n[k][leg], ob.force_world_n[k][leg]);
  EXPECT_EQ(oa.cost, ob.cost);
}

INSTANTIATE_TEST_SUITE_P(Solvers, ConvexMpcOwnSolvers,
                         ::testing::Values(QpSolverKind::kOwn, QpSolverKind::kOwnActiveSet),
                         [](const ::testing::TestParamInfo<QpSolverKind>& info) {
                           return std::string(qpSolverKindName(info.param));
                         });

// The interior point and the dual active set give the same plan (the active
// set's exact vertex is never costlier).
TEST(ConvexMpc, OwnSolversGiveTheSameForces) {
  MpcConfig a_cfg = config(), b_cfg = config();
  a_cfg.solver = QpSolverKind::kOwn;
  b_cfg.solver = QpSolverKind::kOwnActiveSet;
  a_cfg.mu = b_cfg.mu = 0.4;
  ConvexMpc a(model(), a_cfg), b(model(), b_cfg);
  for (unsigned seed = 0; seed < 8; ++seed) {
    test::MpcScenarioOptions opt;
    opt.stance_feet = seed % 2 ? 2 : 4;
    opt.heavy_load = seed % 3 == 0;
    opt.severity = 1.5;
    const MpcInput in = test::makeMpcScenario(model(), a_cfg, 70 + seed, opt);
    MpcOutput oa, ob;
    ASSERT_TRUE(a.solve(in, oa));
    ASSERT_TRUE(b.solve(in, ob));
    EXPECT_NEAR(oa.cost, ob.cost, 1e-6 * std::max(1.0, std::abs(oa.cost))) << seed;
    EXPECT_LE(ob.cost, oa.cost + 1e-9 * std::max(1.0, std::abs(oa.cost))) << seed;
    for (int k = 0; k < a_cfg.horizon; ++k)
      for (int leg = 0; leg < kNumLegs; ++leg)
        EXPECT_LT((oa.force_world_n[k][leg] - ob.force_world_n[k][leg]).cwiseAbs().maxCoeff(), 0.5) << seed;
  }
}

// ---------------- loco-manipulation MPC: f_m as decision variables ----------------

double maxStateDiff(const MpcState& a, const MpcState& b) {
  return std::max({(a.rpy_rad - b.rpy_rad).cwiseAbs().maxCoeff(), (a.position_m - b.position_m).cwiseAbs().maxCoeff(),
                   (a.omega_world_radps - b.omega_world_radps).cwiseAbs().maxCoeff(),
                   (a.velocity_world_mps - b.velocity_world_mps).cwiseAbs().maxCoeff()});
}

void expectSamePlan(const MpcOutput& a, const MpcOutput& b, int horizon, double tol, const std::string& what) {
  for (int k = 0; k < horizon; ++k) {
    for (int leg = 0; leg < kNumLegs; ++leg)
      EXPECT_LT((a.force_world_n[k][leg] - b.force_world_n[k][leg]).cwiseAbs().maxCoeff(), tol)
          << what << " step " << k << " leg " << leg;
    EXPECT_LT(maxStateDiff(a.predicted[k], b.predicted[k]), tol) << what << " step " << k;
  }
  EXPECT_NEAR(a.cost, b.cost, tol * std::max(1.0, std::abs(a.cost))) << what;
}

// eq:fm_constr with f_m = 0: the loco-manipulation MPC is the baseline MPC.
TEST(LocoManipulationMpc, ZeroForceEqualsBaselineInBothForms) {
  for (ManipulationForceForm form : {ManipulationForceForm::kDecision, ManipulationForceForm::kKnownInput}) {
    MpcConfig cfg = config();
    cfg.manipulation_force = form;
    ConvexMpc base(model(), cfg), loco(model(), cfg);
    for (unsigned seed = 0; seed < 6; ++seed) {
      test::MpcScenarioOptions opt;
      opt.stance_feet = seed % 2 ? 2 : 4;
      opt.severity = 1.0 + 0.2 * seed;
      MpcInput in = test::makeMpcScenario(model(), cfg, 300 + seed, opt);
      in.has_manipulation_force = false;
      MpcOutput ob, ol;
      ASSERT_TRUE(base.solve(in, ob));
      in.has_manipulation_force = true;
      for (int k = 0; k < cfg.horizon; ++k) {
        in.manipulation_force_world_n[k].setZero();
        BasePose pose;
        pose.position_m = in.reference[k].position_m;
        in.gripper_position_world_m[k] = model().gripperPositionWorld(pose, 0.3);
      }
      ASSERT_TRUE(loco.solve(in, ol));
      const int extra = form == ManipulationForceForm::kDecision ? 3 * cfg.horizon : 0;
      EXPECT_EQ(ol.stance_variables, ob.stance_variables + extra);
      expectSamePlan(ob, ol, cfg.horizon, 1e-9, std::string(manipulationForceFormName(form)) + " seed " +
                                                    std::to_string(seed));
    }
  }
}

// A non-zero planned force: the decision form (f_m variables, equality rows)
// and the known-input form give the same plan; the QP's f_m equals f_m_des.
TEST(LocoManipulationMpc, DecisionAndKnownInputFormsAgree) {
  MpcConfig dcfg = config(), kcfg = config();
  dcfg.manipulation_force = ManipulationForceForm::kDecision;
  kcfg.manipulation_force = ManipulationForceForm::kKnownInput;
  ConvexMpc dec(model(), dcfg), known(model(), kcfg);
  for (unsigned seed = 0; seed < 8; ++seed) {
    test::MpcScenarioOptions opt;
    opt.stance_feet = seed % 2 ? 2 : 4;
    opt.heavy_load = true;
    opt.severity = 1.0 + 0.25 * seed;
    MpcInput in = test::makeMpcScenario(model(), dcfg, 500 + seed, opt);
    for (int k = 0; k < dcfg.horizon; ++k)  // a time-varying force: the lift's acceleration phase
      in.manipulation_force_world_n[k] += Vec3(3.0 * std::sin(0.7 * k + seed), -2.0, -12.0 * std::cos(0.4 * k));
    MpcOutput od, ok;
    ASSERT_TRUE(dec.solve(in, od)) << seed;
    ASSERT_TRUE(known.solve(in, ok)) << seed;
    expectSamePlan(od, ok, dcfg.horizon, 1e-9, "seed " + std::to_string(seed));
    for (int k = 0; k < dcfg.horizon; ++k) {
      EXPECT_LT((od.manipulation_force_world_n[k] - in.manipulation_force_world_n[k]).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_EQ(ok.manipulation_force_world_n[k], in.manipulation_force_world_n[k]);
    }
    EXPECT_EQ(od.stance_variables, ok.stance_variables + 3 * dcfg.horizon);
  }
  CondensedQp qp(model(), dcfg);
  ASSERT_TRUE(qp.build(test::makeMpcScenario(model(), dcfg, 1, {}), false));
  EXPECT_EQ(qp.manipulationVarIndex(0), -1);  // the baseline has no f_m variables
}

// The IPM and Ipopt solve the decision form to the same plan (cross-check).
TEST(LocoManipulationMpc, DecisionFormAgreesAcrossSolvers) {
  MpcConfig cfg = config();
  cfg.manipulation_force = ManipulationForceForm::kDecision;
  test::MpcScenarioOptions opt;
  opt.heavy_load = true;
  const MpcInput in = test::makeMpcScenario(model(), cfg, 77, opt);
  MpcOutput ref;
  ConvexMpc own(model(), cfg);
  ASSERT_TRUE(own.solve(in, ref));
  for (QpSolverKind kind : {QpSolverKind::kOwn, QpSolverKind::kIpopt}) {
    MpcConfig c = cfg;
    c.solver = kind;
    ConvexMpc other(model(), c);
    MpcOutput o;
    ASSERT_TRUE(other.solve(in, o)) << qpSolverKindName(kind);
    for (int k = 0; k < cfg.horizon; ++k) {
      for (int leg = 0; leg < kNumLegs; ++leg)
        EXPECT_LT((o.force_world_n[k][leg] - ref.force_world_n[k][leg]).cwiseAbs().maxCoeff(), 0.5)
            << qpSolverKindName(kind);
      EXPECT_LT((o.manipulation_force_world_n[k] - in.manipulation_force_world_n[k]).cwiseAbs().maxCoeff(), 1e-4)
          << qpSolverKindName(kind);
    }
  }
}

// ---------------- config ----------------

TEST(MpcConfig, LoadsTheShippedFile) {
  const MpcConfig c = config();
  EXPECT_EQ(c.horizon, 10);
  EXPECT_DOUBLE_EQ(c.dt_s, 0.05);
  EXPECT_EQ(c.solve_every_ticks, 33);
  EXPECT_DOUBLE_EQ(c.state_weights[5], 50.0);
  EXPECT_DOUBLE_EQ(c.force_weight, 1e-5);  // Aliengo-tuned (docs/locomotion.md)
  EXPECT_DOUBLE_EQ(c.state_weights[0], 5.0);
  EXPECT_DOUBLE_EQ(c.mu, 0.6);
  EXPECT_EQ(c.solver, QpSolverKind::kOwnActiveSet);
  EXPECT_EQ(c.manipulation_force, ManipulationForceForm::kKnownInput);  // shipped: same plan, cheaper (mpc.yaml)
}

std::string validYaml() {
  return "mpc:\n  horizon: 10\n  dt_s: 0.05\n  solve_every_ticks: 33\n"
         "  state_weights: [0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1]\n"
         "  force_weight: 4.0e-5\n  mu: 0.6\n  fz_min_n: 0.0\n  fz_max_n: 250.0\n"
         "  solver: own\n  max_iterations: 50\n  tolerance: 1.0e-9\n";
}

void expectError(const std::string& text, const std::string& needle) {
  try {
    loadMpcConfigFromString(text, "mpc_test.yaml");
    FAIL() << "no error for: " << needle;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mpc_test.yaml:"), std::string::npos) << e.what();
  }
}

TEST(MpcConfig, ManipulationForceFormIsOptionalAndChecked) {
  EXPECT_EQ(loadMpcConfigFromString(validYaml(), "mpc_test.yaml").manipulation_force, ManipulationForceForm::kDecision);
  EXPECT_EQ(loadMpcConfigFromString(validYaml() + "  manipulation_force: known_input\n", "mpc_test.yaml").manipulation_force,
            ManipulationForceForm::kKnownInput);
  expectError(validYaml() + "  manipulation_force: eliminated\n", "mpc.manipulation_force");
}

TEST(MpcConfig, StrictErrorsNameFileLineKey) {
  EXPECT_NO_THROW(loadMpcConfigFromString(validYaml(), "mpc_test.yaml"));
  expectError(validYaml() + "  horizn: 3\n", "horizn");
  std::string t = validYaml();
  t.replace(t.find("horizon: 10"), 11, "horizon: 40");
  expectError(t, "mpc.horizon");
  t = validYaml();
  t.replace(t.find("solver: own"), 11, "solver: osqp");
  expectError(t, "mpc.solver");
  t = validYaml();
  t.replace(t.find("solver: own"), 11, "solver: own_active_set");
  EXPECT_EQ(loadMpcConfigFromString(t, "mpc_test.yaml").solver, QpSolverKind::kOwnActiveSet);
  t = validYaml();
  t.replace(t.find("fz_max_n: 250.0"), 15, "fz_max_n: -1.0");
  expectError(t, "fz_max_n");
  t = validYaml();
  t.replace(t.find("[0.25, 0.25, 10, "), 17, "[0.25, 10, ");
  expectError(t, "state_weights");
}

}  // namespace
}  // namespace locoman
