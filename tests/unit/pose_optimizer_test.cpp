// Pose optimisation (eq. nlp_cost - fm): analytic derivatives against finite
// differences and Ipopt's derivative checker, constraints at the solution,
// the weight presets, warm start vs cold, stacked vs per knot, the door-frame
// collision constraint, failure handling, and the coroutine-sliced solve.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/coroutine.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/pose/pose_optimizer.hpp"
#include "support/alloc_counter.hpp"

using namespace locoman;

namespace {

const RobotModel& model() {
  static const RobotModel m(loadRobotConfig("config/robot/aliengo.yaml"));
  return m;
}

PoseConfig config() { return loadPoseConfig("config/controller/pose.yaml"); }

constexpr double kG = 9.81;

/// Lifting a 3 kg box from the ground over the horizon: gripper from z0 up by dz per knot.
PoseInput liftInput(int N, double z0 = 0.0, double dz = 0.01, double mass = 3.0) {
  PoseInput in;
  in.num_knots = N;
  in.com_offset_legs_body_m = Vec3(0.002, 0.0, -0.04);
  for (int k = 0; k < N; ++k) {
    PoseKnotInput& c = in.knots[k];
    c.gripper_target_m = Vec3(0.55, 0.0, z0 + dz * k);
    c.force_n = Vec3(0.0, 0.0, mass * kG);
    c.com_height_ref_m = 0.34;
    c.rpy_ref_rad = Vec3::Zero();
    c.ground_height_m = 0.0;
  }
  return in;
}

/// Door handle: gripper on the handle in front of the free-edge post (config/world/door.yaml geometry).
PoseInput doorInput(int N) {
  PoseInput in;
  in.num_knots = N;
  in.com_offset_legs_body_m = Vec3(0.002, 0.0, -0.04);
  for (int k = 0; k < N; ++k) {
    PoseKnotInput& c = in.knots[k];
    c.gripper_target_m = Vec3(0.93, -0.35, 0.55 - 0.005 * k);
    c.force_n = Vec3(0.0, 0.0, -8.0);  // pressing the lever down
    c.com_height_ref_m = 0.34;
    c.roll_target_rad = -0.02 * k;
    c.pitch_target_rad = 0.01;
    c.arm_target_rad = -0.40;
  }
  return in;
}

double horizontalDistance(const Vec3& p, const PoseObstacle& o) { return std::hypot(p.x() - o.x_m, p.y() - o.y_m); }

/// Check points of a reference, in world (trunk points then arm points), from the config.
std::vector<Vec3> checkPoints(const PoseConfig& cfg, const PoseReference& r) {
  const Mat3 R = rotationFromEuler(r.rpy_rad);
  std::vector<Vec3> pts;
  for (int i = 0; i < cfg.collision.num_body_points; ++i)
    pts.push_back(r.trunk_position_m + R * cfg.collision.body_points_m[i]);
  const ArmConfig& a = model().config().arm;
  for (int i = 0; i < cfg.collision.num_arm_points; ++i) {
    const double L = cfg.collision.arm_fractions[i] * a.link_length_m;
    pts.push_back(r.trunk_position_m +
                  R * (a.mount_m + Vec3(L * std::cos(r.arm_q_rad), 0.0, -L * std::sin(r.arm_q_rad))));
  }
  return pts;
}

/// A varied, non-trivial point for derivative checks.
void testPoint(int k, double* x) {
  const double base[kPoseVarsPerKnot] = {0.2, -0.05, 0.33, 0.07, -0.12, 0.3, 0.9, 3.0, -2.0, 29.0};
  for (int i = 0; i < kPoseVarsPerKnot; ++i) x[i] = base[i] * (1.0 + 0.1 * k) + 0.01 * i * k;
}

PoseInput fullInput() {
  PoseInput in = doorInput(2);
  in.constrain_roll = true;
  in.constrain_pitch_and_arm = true;
  in.num_obstacles = 2;
  in.obstacles[0] = {1.0, -0.5, 0.072};
  in.obstacles[1] = {0.6, 0.4, 0.05};
  return in;
}

void expectAllConstraintsHold(const PoseConfig& cfg, const PoseInput& in, const PosePlan& plan, double tol) {
  for (int k = 0; k < in.num_knots; ++k) {
    const PoseReference& r = plan.knots[k];
    const PoseKnotInput& c = in.knots[k];
    ASSERT_TRUE(r.valid && r.fresh) << "knot " << k;
    EXPECT_TRUE(poseStatusGood(r.status)) << poseStatusName(r.status);
    // eq. (Xe), (fm)
    EXPECT_LT((r.gripper_m - c.gripper_target_m).norm(), tol) << "knot " << k;
    EXPECT_LT((model().gripperPositionWorld(BasePose{r.trunk_position_m, r.rpy_rad}, r.arm_q_rad) - c.gripper_target_m)
                  .norm(),
              tol)
        << "gripper via RobotModel, knot " << k;
    EXPECT_LT((r.force_n - c.force_n).norm(), tol);
    // eq. (pz) with the hips of RobotModel
    for (const Vec3& hip : model().hipPositionsWorld(BasePose{r.trunk_position_m, r.rpy_rad})) {
      EXPECT_GE(hip.z() - c.ground_height_m, cfg.hip_height_min_m - tol);
      EXPECT_LE(hip.z() - c.ground_height_m, cfg.hip_height_max_m + tol);
    }
    // eq. (theta), (qarm)
    EXPECT_GE(r.rpy_rad.x(), cfg.roll_min_rad - tol);
    EXPECT_LE(r.rpy_rad.x(), cfg.roll_max_rad + tol);
    EXPECT_GE(r.rpy_rad.y(), cfg.pitch_min_rad - tol);
    EXPECT_LE(r.rpy_rad.y(), cfg.pitch_max_rad + tol);
    EXPECT_LE(std::abs(r.rpy_rad.z() - c.rpy_ref_rad.z()), cfg.yaw_deviation_rad + tol);
    const ArmConfig& a = model().config().arm;
    EXPECT_GE(r.arm_q_rad, a.joint_min_rad + cfg.arm_joint_margin_rad - tol);
    EXPECT_LE(r.arm_q_rad, a.joint_max_rad - cfg.arm_joint_margin_rad + tol);
    if (in.constrain_roll) {
      EXPECT_NEAR(r.rpy_rad.x(), c.roll_target_rad, tol);
    }
    if (in.constrain_pitch_and_arm) {
      EXPECT_NEAR(r.rpy_rad.y(), c.pitch_target_rad, tol);
      EXPECT_NEAR(r.arm_q_rad, c.arm_target_rad, tol);
    }
    for (int o = 0; o < in.num_obstacles; ++o)
      for (const Vec3& p : checkPoints(cfg, r))
        EXPECT_GE(horizontalDistance(p, in.obstacles[o]), in.obstacles[o].radius_m + cfg.collision.clearance_m - tol);
    // CoM / trunk relation: p_r = trunk + R c(q_arm)
    const Vec3 c_body = in.com_offset_legs_body_m + armComOffsetInBody(model(), r.arm_q_rad);
    EXPECT_LT((r.com_position_m - (r.trunk_position_m + rotationFromEuler(r.rpy_rad) * c_body)).norm(), 1e-12);
    // tau = J_arm^T f_m with RobotModel's arm Jacobian
    const Vec3 J = model().armJacobianWorld(BasePose{r.trunk_position_m, r.rpy_rad}, r.arm_q_rad);
    EXPECT_NEAR(r.arm_torque_nm, J.dot(r.force_n), 1e-9);
  }
}

}  // namespace

TEST(PoseConfig, LoadsStrictlyWithPresets) {
  const PoseConfig c = config();
  EXPECT_EQ(c.preset, PosePreset::kBaseline);
  EXPECT_EQ(c.weights.com_height, c.presets[static_cast<int>(PosePreset::kBaseline)].com_height);
  // lower Q_p -> squat, lower Q_Theta (pitch) -> pitch
  EXPECT_LT(c.presets[1].com_height, c.presets[0].com_height);
  EXPECT_LT(c.presets[2].rpy.y(), c.presets[0].rpy.y());
  EXPECT_EQ(c.collision.num_body_points, 8);
  EXPECT_EQ(c.collision.num_arm_points, 2);
  std::ifstream f("config/controller/pose.yaml");
  std::stringstream s;
  s << f.rdbuf();
  const std::string text = s.str();
  try {
    loadPoseConfigFromString(text + "  bogus_key: 1\n", "pose.yaml");
    ADD_FAILURE() << "unknown key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bogus_key"), std::string::npos) << e.what();
  }
  std::string bad = text;
  bad.replace(bad.find("preset: baseline"), 16, "preset: crouch");
  EXPECT_THROW(loadPoseConfigFromString(bad, "pose.yaml"), Error);
}

// The static-balance range: a held load ahead pushes p_r back; inside the
// range the term is zero, outside its derivatives match central differences.
TEST(PoseNlp, SupportPenaltyShiftsTheRobotBehindAHeldLoad) {
  const PoseConfig cfg = config();
  PoseInput in = liftInput(2, 0.0, 0.01, 8.0);
  in.has_support = true;
  in.support_weight = 1.0e4;
  in.held_mass_kg = 8.0;
  in.held_com_offset_m = Vec3(0.07, 0.0, -0.1);
  for (int k = 0; k < in.num_knots; ++k) {
    in.knots[k].support_min_x_m = -0.18;
    in.knots[k].support_max_x_m = 0.18;
    in.knots[k].support_min_y_m = -0.08;
    in.knots[k].support_max_y_m = 0.08;
  }
  PoseNlp nlp(model(), cfg);
  nlp.setInput(in);
  double x[kPoseVarsPerKnot];
  testPoint(0, x);
  const double M = model().totalMass(), m = 8.0;
  const double obj_x = in.knots[0].gripper_target_m.x() + 0.07;
  const double hi = ((M + m) * 0.18 - m * obj_x) / M;
  x[0] = hi - 0.01;  // inside: no support cost
  x[1] = 0.0;
  PoseInput off = in;
  off.has_support = false;
  PoseNlp plain(model(), cfg);
  plain.setInput(off);
  EXPECT_NEAR(nlp.cost(0, x), plain.cost(0, x), 1e-12);
  x[0] = hi + 0.02;  // 2 cm beyond
  EXPECT_NEAR(nlp.cost(0, x) - plain.cost(0, x), 1.0e4 * 0.02 * 0.02, 1e-9);
  double grad[kPoseVarsPerKnot];
  nlp.gradient(0, x, grad);
  const double h = 1e-7;
  double xp[kPoseVarsPerKnot], xm[kPoseVarsPerKnot];
  std::memcpy(xp, x, sizeof x);
  std::memcpy(xm, x, sizeof x);
  xp[0] += h;
  xm[0] -= h;
  EXPECT_NEAR(grad[0], (nlp.cost(0, xp) - nlp.cost(0, xm)) / (2 * h), 1e-4);
  std::vector<double> lambda(nlp.rowsPerKnot(), 0.0);
  const MatX H = nlp.hessianDense(0, x, 1.0, lambda.data());
  const MatX Hp = plain.hessianDense(0, x, 1.0, lambda.data());
  EXPECT_NEAR(H(0, 0) - Hp(0, 0), 2.0e4, 1e-9);
  // Solved with a stiff penalty: the whole-robot CoM sits at (or just beyond) the range, behind the load.
  in.support_weight = 1.0e7;
  PoseOptimizer opt(model(), cfg);
  const PosePlan plan = opt.solve(in);
  ASSERT_TRUE(poseStatusGood(plan.status)) << poseStatusName(plan.status);
  PoseOptimizer free_opt(model(), cfg);
  const PosePlan free_plan = free_opt.solve(off);
  EXPECT_LT(plan.knots[0].com_position_m.x(), free_plan.knots[0].com_position_m.x() + 1e-9);
  EXPECT_LT(plan.knots[0].com_position_m.x(), hi + 0.005);
  EXPECT_LT(plan.knots[0].com_position_m.x(), free_plan.knots[0].com_position_m.x() - 0.02);
}

TEST(PoseNlp, AnalyticDerivativesMatchCentralDifferences) {
  const PoseConfig cfg = config();
  PoseNlp nlp(model(), cfg);
  nlp.setInput(fullInput());
  const int m = nlp.rowsPerKnot();
  ASSERT_EQ(m, 10 + 1 + 2 + 10 * 2);  // + roll, pitch and arm targets
  for (int k = 0; k < 2; ++k) {
    double x[kPoseVarsPerKnot];
    testPoint(k, x);
    double grad[kPoseVarsPerKnot];
    nlp.gradient(k, x, grad);
    const MatX J = nlp.jacobianDense(k, x);
    std::vector<double> lambda(m);
    for (int r = 0; r < m; ++r) lambda[r] = 0.3 + 0.1 * r * (r % 2 ? -1.0 : 1.0);
    const double obj_factor = 0.7;
    const MatX H = nlp.hessianDense(k, x, obj_factor, lambda.data());
    EXPECT_LT((H - H.transpose()).norm(), 1e-12);
    const double h = 1e-6;
    for (int i = 0; i < kPoseVarsPerKnot; ++i) {
      double xp[kPoseVarsPerKnot], xm[kPoseVarsPerKnot];
      std::memcpy(xp, x, sizeof x);
      std::memcpy(xm, x, sizeof x);
      xp[i] += h;
      xm[i] -= h;
      // gradient
      const double fd = (nlp.cost(k, xp) - nlp.cost(k, xm)) / (2 * h);
      EXPECT_NEAR(grad[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "grad " << i;
      // Jacobian column
      std::vector<double> gp(m), gm(m);
      nlp.constraints(k, xp, gp.data());
      nlp.constraints(k, xm, gm.data());
      for (int r = 0; r < m; ++r)
        EXPECT_NEAR(J(r, i), (gp[r] - gm[r]) / (2 * h), 1e-6) << "jac row " << r << " col " << i;
      // Hessian column: derivative of the Lagrangian gradient
      double gpp[kPoseVarsPerKnot], gmm[kPoseVarsPerKnot];
      nlp.gradient(k, xp, gpp);
      nlp.gradient(k, xm, gmm);
      const MatX Jp = nlp.jacobianDense(k, xp), Jm = nlp.jacobianDense(k, xm);
      Eigen::Map<const VecX> lam(lambda.data(), m);
      for (int j = 0; j < kPoseVarsPerKnot; ++j) {
        const double lp = obj_factor * gpp[j] + Jp.col(j).dot(lam);
        const double lm = obj_factor * gmm[j] + Jm.col(j).dot(lam);
        const double fdh = (lp - lm) / (2 * h);
        EXPECT_NEAR(H(j, i), fdh, 1e-5 * std::max(1.0, std::abs(fdh))) << "hess " << j << "," << i;
      }
    }
    // The Jacobian pattern holds every nonzero (a zero outside it would be lost).
    int rows[kPoseMaxJacobianPerKnot], cols[kPoseMaxJacobianPerKnot];
    nlp.jacobianPattern(rows, cols);
    MatX inPattern = MatX::Zero(m, kPoseVarsPerKnot);
    for (int n = 0; n < nlp.jacobianNonzerosPerKnot(); ++n) {
      EXPECT_EQ(inPattern(rows[n], cols[n]), 0.0) << "duplicate entry";
      inPattern(rows[n], cols[n]) = 1.0;
    }
    EXPECT_EQ(nlp.jacobianNonzerosPerKnot(), static_cast<int>(inPattern.sum()));
  }
}

TEST(PoseNlp, EvaluationsAllocateNothing) {
  PoseNlp nlp(model(), config());
  nlp.setInput(fullInput());
  double x[kPoseVarsPerKnot], g[kPoseMaxRowsPerKnot], grad[kPoseVarsPerKnot], jac[kPoseMaxJacobianPerKnot],
      hess[kPoseHessianPerKnot], lambda[kPoseMaxRowsPerKnot], xl[kPoseVarsPerKnot], xu[kPoseVarsPerKnot],
      gl[kPoseMaxRowsPerKnot], gu[kPoseMaxRowsPerKnot];
  for (double& l : lambda) l = 0.5;
  testPoint(1, x);
  const long before = locoman::test::allocationCount();
  double sum = nlp.cost(1, x);
  nlp.gradient(1, x, grad);
  nlp.constraints(1, x, g);
  nlp.jacobianValues(1, x, jac);
  nlp.hessianValues(1, x, 1.0, lambda, hess);
  nlp.bounds(1, xl, xu, gl, gu);
  sum += nlp.violation(1, x) + nlp.reference(1, x).arm_torque_nm;
  nlp.initialGuess(1, x);
  EXPECT_EQ(locoman::test::allocationCount() - before, 0);
  EXPECT_TRUE(std::isfinite(sum + hess[0] + jac[0] + g[0] + grad[0]));
}

TEST(PoseOptimizer, PassesIpoptSecondOrderDerivativeChecker) {
  PoseOptimizer opt(model(), config());
  const PoseInput in = fullInput();
  double x[2 * kPoseVarsPerKnot];
  testPoint(0, x);
  testPoint(1, x + kPoseVarsPerKnot);
  const std::string report = opt.derivativeCheck(in, x);
  EXPECT_NE(report.find("Starting derivative checker for first derivatives"), std::string::npos) << report;
  EXPECT_NE(report.find("Starting derivative checker for second derivatives"), std::string::npos) << report;
  EXPECT_NE(report.find("No errors detected by derivative checker."), std::string::npos) << report;
  EXPECT_EQ(report.find("Derivative checker detected"), std::string::npos) << report;
  // print_all: every gradient entry and Hessian entries of the cost and of the constraints were compared.
  auto count = [&](const std::string& what) {
    int n = 0;
    for (auto pos = report.find(what); pos != std::string::npos; pos = report.find(what, pos + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("grad_f["), 2 * kPoseVarsPerKnot);
  EXPECT_GT(count("obj_hess["), 0);
  EXPECT_GT(count("_hess["), count("obj_hess["));
  for (std::size_t pos = report.find('\n'); pos != std::string::npos; pos = report.find('\n', pos + 1))
    EXPECT_NE(report.compare(pos + 1, 1, "*"), 0) << "flagged entry: " << report.substr(pos + 1, 120);
}

TEST(PoseOptimizer, EveryConstraintHoldsAtTheSolution) {
  const PoseConfig cfg = config();
  for (PoseSolveMode mode : {PoseSolveMode::kStacked, PoseSolveMode::kPerKnot}) {
    PoseOptimizer opt(model(), cfg);
    opt.setMode(mode);
    const PoseInput in = liftInput(10);
    const PosePlan& plan = opt.solve(in);
    EXPECT_TRUE(poseStatusGood(plan.status)) << poseStatusName(plan.status);
    EXPECT_LE(plan.max_violation, 1e-6);
    EXPECT_EQ(plan.solves, mode == PoseSolveMode::kStacked ? 1 : 10);
    expectAllConstraintsHold(cfg, in, plan, 1e-6);
  }
  // With the roll target and the door frame, and with the whole rigid-grasp attitude.
  {
    PoseOptimizer held(model(), cfg);
    PoseInput in = doorInput(10);
    in.constrain_roll = true;
    in.constrain_pitch_and_arm = true;
    in.num_obstacles =
        doorFramePostObstacles(Vec3(1.0, 0.45, 0.0), Vec3(0.0, -1.0, 0.0), 0.9, 0.01, 0.08, 0.12, in.obstacles.data());
    const PosePlan& plan = held.solve(in);
    EXPECT_TRUE(poseStatusGood(plan.status)) << poseStatusName(plan.status);
    expectAllConstraintsHold(cfg, in, plan, 1e-6);
  }
  PoseOptimizer opt(model(), cfg);
  PoseInput in = doorInput(10);
  in.constrain_roll = true;
  // config/world/door.yaml: hinge (1, 0.45, 0), closed direction -y, width 0.9, gap 0.01, posts 0.08 x 0.12.
  in.num_obstacles =
      doorFramePostObstacles(Vec3(1.0, 0.45, 0.0), Vec3(0.0, -1.0, 0.0), 0.9, 0.01, 0.08, 0.12, in.obstacles.data());
  ASSERT_EQ(in.num_obstacles, 2);
  EXPECT_NEAR(in.obstacles[0].y_m, 0.50, 1e-12);
  EXPECT_NEAR(in.obstacles[1].y_m, -0.50, 1e-12);
  EXPECT_NEAR(in.obstacles[1].x_m, 1.0, 1e-12);
  EXPECT_NEAR(in.obstacles[1].radius_m, 0.5 * std::hypot(0.08, 0.12), 1e-12);
  const PosePlan& plan = opt.solve(in);
  EXPECT_TRUE(poseStatusGood(plan.status)) << poseStatusName(plan.status);
  expectAllConstraintsHold(cfg, in, plan, 1e-6);
}

TEST(PoseOptimizer, PresetsGiveSquatPitchAndMixedPoses) {
  // A low object (on the ground): the arm alone cannot reach it at the reference height.
  const PoseInput in = liftInput(1, 0.0, 0.0);
  PoseReference r[kNumPosePresets];
  for (int p = 0; p < kNumPosePresets; ++p) {
    PoseOptimizer opt(model(), config());
    opt.setPreset(static_cast<PosePreset>(p));
    const PosePlan& plan = opt.solve(in);
    ASSERT_TRUE(poseStatusGood(plan.status)) << posePresetName(static_cast<PosePreset>(p));
    r[p] = plan.knots[0];
  }
  const PoseReference &base = r[0], &squat = r[1], &pitch = r[2], &mixed = r[3];
  // squat: lower CoM than the baseline, pitch: larger |pitch|, mixed in between.
  EXPECT_LT(squat.com_position_m.z(), base.com_position_m.z() - 0.02);
  EXPECT_GT(std::abs(pitch.rpy_rad.y()), std::abs(base.rpy_rad.y()) + 0.005);
  EXPECT_LT(std::abs(squat.rpy_rad.y()), std::abs(mixed.rpy_rad.y()));
  EXPECT_LT(std::abs(mixed.rpy_rad.y()), std::abs(pitch.rpy_rad.y()));
  EXPECT_LT(squat.com_position_m.z(), mixed.com_position_m.z());
  EXPECT_LT(mixed.com_position_m.z(), pitch.com_position_m.z());
  // All reach the object.
  for (const PoseReference& x : r) EXPECT_LT((x.gripper_m - in.knots[0].gripper_target_m).norm(), 1e-6);
}

TEST(PoseOptimizer, WarmReOptimizeMatchesColdSolve) {
  // The mixed preset (a unique optimum on this floor-level lift; the baseline
  // preset's arm has two nearly equal ones at the last knots).
  PoseConfig cfg = config();
  cfg.preset = PosePreset::kMixed;
  cfg.weights = cfg.presets[static_cast<int>(PosePreset::kMixed)];
  for (PoseSolveMode mode : {PoseSolveMode::kStacked, PoseSolveMode::kPerKnot}) {
    PoseOptimizer warm(model(), cfg);
    warm.setMode(mode);
    warm.solve(liftInput(10, 0.0));
    const int cold_iterations = warm.plan().iterations;
    // Next cycle: the lift has moved on by a little.
    const PoseInput next = liftInput(10, 0.004);
    const PosePlan w = warm.solve(next);
    PoseOptimizer cold(model(), cfg);
    cold.setMode(mode);
    const PosePlan c = cold.solve(next);
    ASSERT_TRUE(poseStatusGood(w.status) && poseStatusGood(c.status));
    for (int k = 0; k < 10; ++k) {
      EXPECT_LT((w.knots[k].com_position_m - c.knots[k].com_position_m).norm(), 1e-6) << k;
      EXPECT_LT((w.knots[k].rpy_rad - c.knots[k].rpy_rad).norm(), 1e-6) << k;
      EXPECT_NEAR(w.knots[k].arm_q_rad, c.knots[k].arm_q_rad, 1e-6) << k;
    }
    EXPECT_LT(w.iterations, c.iterations) << "warm start saves iterations";
    EXPECT_GT(cold_iterations, 0);
  }
}

TEST(PoseOptimizer, StackedMatchesPerKnotWithinOneMillimetreAndMilliradian) {
  const PoseConfig cfg = config();
  PoseOptimizer stacked(model(), cfg), per(model(), cfg);
  stacked.setMode(PoseSolveMode::kStacked);
  per.setMode(PoseSolveMode::kPerKnot);
  double max_p = 0.0, max_a = 0.0;
  for (int cycle = 0; cycle < 8; ++cycle) {
    const PoseInput in = liftInput(10, 0.004 * cycle);
    const PosePlan& a = stacked.solve(in);
    const PosePlan& b = per.solve(in);
    for (int k = 0; k < 10; ++k) {
      max_p = std::max(max_p, (a.knots[k].com_position_m - b.knots[k].com_position_m).cwiseAbs().maxCoeff());
      max_a = std::max({max_a, (a.knots[k].rpy_rad - b.knots[k].rpy_rad).cwiseAbs().maxCoeff(),
                        std::abs(a.knots[k].arm_q_rad - b.knots[k].arm_q_rad)});
    }
  }
  // The paper's budget is 1 mm / 1 mrad; the two forms are the same problem, so far closer.
  EXPECT_LT(max_p, 1e-4);
  EXPECT_LT(max_a, 1e-4);
  std::printf("[ info     ] stacked vs per knot over 8 cycles: max |dp| %.2e m, max |dangle| %.2e rad\n", max_p, max_a);
}

TEST(PoseOptimizer, DoorFrameConstraintBecomesActive) {
  const PoseConfig cfg = config();
  PoseInput in = doorInput(1);
  PoseOptimizer free_opt(model(), cfg);
  const PoseReference free_pose = free_opt.solve(in).knots[0];
  ASSERT_TRUE(poseStatusGood(free_pose.status));
  // A post right where the free pose's arm mid-point is (offset 3 cm sideways).
  const std::vector<Vec3> pts = checkPoints(cfg, free_pose);
  const Vec3 mid = pts[cfg.collision.num_body_points];  // arm fraction 0.5
  in.num_obstacles = 1;
  in.obstacles[0] = {mid.x(), mid.y() - 0.03, 0.04};
  const double need = 0.04 + cfg.collision.clearance_m;
  double free_min = 1e9;
  for (const Vec3& p : pts) free_min = std::min(free_min, horizontalDistance(p, in.obstacles[0]));
  ASSERT_LT(free_min, need) << "the free pose must hit the post for this test";

  PoseOptimizer opt(model(), cfg);
  const PosePlan& plan = opt.solve(in);
  ASSERT_TRUE(poseStatusGood(plan.status)) << poseStatusName(plan.status);
  double min_d = 1e9;
  for (const Vec3& p : checkPoints(cfg, plan.knots[0])) min_d = std::min(min_d, horizontalDistance(p, in.obstacles[0]));
  EXPECT_GE(min_d, need - 1e-6);
  EXPECT_LT(min_d, need + 1e-4) << "the constraint is active (the pose sits on it)";
  EXPECT_LT((plan.knots[0].gripper_m - in.knots[0].gripper_target_m).norm(), 1e-6);
  EXPECT_GT((plan.knots[0].rpy_rad - free_pose.rpy_rad).norm() + std::abs(plan.knots[0].arm_q_rad - free_pose.arm_q_rad),
            1e-3);
  // The multiplier of an active constraint is nonzero.
  double max_lambda = 0.0;
  const int first_collision_row = 10;
  for (int r = first_collision_row; r < opt.nlp().rowsPerKnot(); ++r)
    max_lambda = std::max(max_lambda, std::abs(opt.state().warm[0].lambda[r]));
  EXPECT_GT(max_lambda, 1e-6);
}

TEST(PoseOptimizer, FailureKeepsTheLastGoodSolutionAndNeverNaNs) {
  const PoseConfig cfg = config();
  PoseOptimizer opt(model(), cfg);
  PoseInput in = liftInput(3);
  // Out of reach before any good solve: reported, finite, not valid.
  PoseInput bad = in;
  bad.knots[1].gripper_target_m = Vec3(0.5, 0.0, 2.5);
  const PosePlan& p0 = opt.solve(bad);
  EXPECT_FALSE(poseStatusGood(p0.status));
  EXPECT_FALSE(p0.knots[1].valid);
  EXPECT_TRUE(p0.knots[1].com_position_m.allFinite() && p0.knots[1].rpy_rad.allFinite());
  // A good cycle, then the bad one again: the last good poses are kept.
  opt.resetWarmStart();
  const PosePlan good = opt.solve(in);
  ASSERT_TRUE(poseStatusGood(good.status));
  const PosePlan& p1 = opt.solve(bad);
  EXPECT_FALSE(poseStatusGood(p1.status)) << poseStatusName(p1.status);
  EXPECT_FALSE(p1.knots[1].fresh);
  EXPECT_TRUE(p1.knots[1].valid);
  EXPECT_EQ(p1.knots[1].com_position_m, good.knots[1].com_position_m);
  EXPECT_EQ(p1.knots[1].arm_q_rad, good.knots[1].arm_q_rad);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(p1.knots[k].com_position_m.allFinite());
  // The iteration cap is reported as such and also keeps the last good pose.
  PoseConfig capped = cfg;
  capped.solver.max_iterations = 1;
  PoseOptimizer c(model(), capped);
  const PosePlan& pc = c.solve(in);
  EXPECT_EQ(pc.status, PoseStatus::kIterationLimit);
  EXPECT_FALSE(pc.knots[0].valid);
  // Malformed input is an error, not a solve.
  PoseInput nan_in = in;
  nan_in.knots[0].force_n.x() = std::nan("");
  EXPECT_THROW(opt.solve(nan_in), Error);
  PoseInput zero = in;
  zero.num_knots = 0;
  EXPECT_THROW(opt.solve(zero), Error);
}

namespace {
struct SlicedSolve {
  PoseOptimizer* opt;
  const PoseInput* in;
  void operator()(Coroutine&) { opt->solve(*in); }
};
// Yields once per Ipopt iteration (and between knot solves).
void yieldHook(void* ctx, const PoseIterationInfo& info) {
  if (info.point == PoseHookPoint::kIterationEnd || info.point == PoseHookPoint::kBetweenSolves)
    static_cast<Coroutine*>(ctx)->yield();
}
// Yields at every hook point (about three times per iteration).
void yieldEverywhere(void* ctx, const PoseIterationInfo&) { static_cast<Coroutine*>(ctx)->yield(); }

bool samePlan(const PosePlan& a, const PosePlan& b) {
  if (a.num_knots != b.num_knots || a.status != b.status || a.iterations != b.iterations) return false;
  for (int k = 0; k < a.num_knots; ++k) {
    const PoseReference &x = a.knots[k], &y = b.knots[k];
    const double va[] = {x.com_position_m.x(), x.com_position_m.y(), x.com_position_m.z(), x.rpy_rad.x(),
                         x.rpy_rad.y(), x.rpy_rad.z(), x.arm_q_rad, x.arm_torque_nm};
    const double vb[] = {y.com_position_m.x(), y.com_position_m.y(), y.com_position_m.z(), y.rpy_rad.x(),
                         y.rpy_rad.y(), y.rpy_rad.z(), y.arm_q_rad, y.arm_torque_nm};
    if (std::memcmp(va, vb, sizeof va) != 0) return false;
  }
  return true;
}
}  // namespace

TEST(PoseOptimizer, CoroutineSolveIsBitIdentical) {
  const PoseConfig cfg = config();
  for (PoseSolveMode mode : {PoseSolveMode::kStacked, PoseSolveMode::kPerKnot}) {
    for (bool everywhere : {false, true}) {
      PoseOptimizer straight(model(), cfg), sliced(model(), cfg);
      straight.setMode(mode);
      sliced.setMode(mode);
      Coroutine co(Coroutine::kDefaultStackBytes);
      sliced.setIterationHook(everywhere ? &yieldEverywhere : &yieldHook, &co);
      for (int cycle = 0; cycle < 5; ++cycle) {
        const PoseInput in = liftInput(10, 0.004 * cycle);
        straight.solve(in);
        SlicedSolve body{&sliced, &in};
        co.start(body);
        int ticks = 0;
        while (co.resume()) ++ticks;  // one resume per simulated tick
        ASSERT_EQ(co.status(), Coroutine::Status::kDone) << co.error();
        EXPECT_TRUE(samePlan(straight.plan(), sliced.plan())) << "cycle " << cycle;
        const PosePlan& p = sliced.plan();
        if (!everywhere) {
          // One slice per Ipopt iteration (+ initialisation, + one between knot solves).
          EXPECT_EQ(ticks, p.iterations + p.solves + (mode == PoseSolveMode::kPerKnot ? p.num_knots - 1 : 0));
        } else {
          EXPECT_GT(ticks, p.iterations + p.solves);
        }
        std::printf("[ info     ] %s, yield at %s, cycle %d: %d Ipopt iterations in %d solve(s), %d resumes\n",
                    mode == PoseSolveMode::kStacked ? "stacked" : "per_knot",
                    everywhere ? "every hook point" : "iterations", cycle, p.iterations, p.solves, ticks + 1);
      }
    }
  }
}

TEST(PoseOptimizer, StateSnapshotReproducesTheNextSolve) {
  const PoseConfig cfg = config();
  PoseOptimizer a(model(), cfg);
  a.solve(liftInput(10, 0.0));
  const PoseOptimizer::State snap = a.state();
  const PosePlan first = a.solve(liftInput(10, 0.004));
  PoseOptimizer b(model(), cfg);
  b.setState(snap);
  const PosePlan second = b.solve(liftInput(10, 0.004));
  EXPECT_TRUE(samePlan(first, second));
}
