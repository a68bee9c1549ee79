#include <gtest/gtest.h>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/model/robot_model.hpp"

using namespace locoman;

namespace {

const RobotModel& model() {
  static const RobotModel m(loadRobotConfig("config/robot/aliengo.yaml"));
  return m;
}

Mat3 numericFootJacobian(int leg, const Vec3& q) {
  const double h = 1e-6;
  Mat3 J;
  for (int j = 0; j < 3; ++j) {
    Vec3 qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    J.col(j) = (model().footPositionInHip(leg, qp) - model().footPositionInHip(leg, qm)) / (2 * h);
  }
  return J;
}

}  // namespace

TEST(RobotModel, MassAndHips) {
  EXPECT_NEAR(model().totalMass(), 11.644 + 4 * (1.993 + 0.639 + 0.207 + 0.06) + 1.2, 1e-9);
  EXPECT_GT(model().hipOffset(0).x(), 0);  // FR
  EXPECT_LT(model().hipOffset(0).y(), 0);
  EXPECT_GT(model().hipOffset(1).y(), 0);  // FL
  EXPECT_LT(model().hipOffset(2).x(), 0);  // RR
  EXPECT_GT(model().hipOffset(3).y(), 0);  // RL
}

TEST(RobotModel, StraightLegPointsDown) {
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 p = model().footPositionInHip(leg, Vec3::Zero());
    EXPECT_NEAR(p.x(), 0.0, 1e-12);
    EXPECT_NEAR(p.y(), legSideSign(leg) * 0.0868, 1e-12);
    EXPECT_NEAR(p.z(), -0.5, 1e-12);
  }
  // Positive thigh angle swings the foot backward.
  EXPECT_LT(model().footPositionInHip(0, Vec3(0, 0.3, 0)).x(), 0.0);
}

TEST(RobotModel, LegChainHasTheLinkLengthsAndEndsAtTheFoot) {
  const Vec3 q(0.3, 0.9, -1.6);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const auto c = model().legChainInBody(leg, q);
    EXPECT_LT((c[0] - model().hipOffset(leg)).norm(), 1e-12);
    EXPECT_NEAR((c[1] - c[0]).norm(), 0.0868, 1e-12);
    EXPECT_NEAR((c[2] - c[1]).norm(), 0.25, 1e-12);
    EXPECT_NEAR((c[3] - c[2]).norm(), 0.25, 1e-12);
    EXPECT_LT((c[3] - model().footPositionInBody(leg, q)).norm(), 1e-12);
    // The hip link is perpendicular to the thigh and to the calf (both move in the leg plane).
    EXPECT_NEAR((c[1] - c[0]).dot(c[2] - c[1]), 0.0, 1e-12);
    EXPECT_NEAR((c[1] - c[0]).dot(c[3] - c[2]), 0.0, 1e-12);
  }
}

TEST(RobotModel, FootJacobianMatchesFiniteDifferences) {
  const Vec3 lo = model().jointMin(), hi = model().jointMax();
  for (int leg = 0; leg < kNumLegs; ++leg)
    for (int i = 0; i <= 4; ++i)
      for (int j = 0; j <= 4; ++j)
        for (int k = 0; k <= 4; ++k) {
          const Vec3 q(lo[0] + (hi[0] - lo[0]) * i / 4.0, lo[1] + (hi[1] - lo[1]) * j / 4.0,
                       lo[2] + (hi[2] - lo[2]) * k / 4.0);
          const Mat3 diff = model().footJacobian(leg, q) - numericFootJacobian(leg, q);
          ASSERT_LT(diff.cwiseAbs().maxCoeff(), 1e-8) << "leg " << leg << " q " << q.transpose();
        }
}

TEST(RobotModel, InverseKinematicsInvertsForwardKinematicsOverTheJointRange) {
  const Vec3 lo = model().jointMin(), hi = model().jointMax();
  int checked = 0;
  for (int leg = 0; leg < kNumLegs; ++leg)
    for (int i = 0; i <= 6; ++i)
      for (int j = 0; j <= 6; ++j)
        for (int k = 0; k <= 6; ++k) {
          const Vec3 q(lo[0] + (hi[0] - lo[0]) * i / 6.0, lo[1] + (hi[1] - lo[1]) * j / 6.0,
                       lo[2] + (hi[2] - lo[2]) * k / 6.0);
          const Vec3 p = model().footPositionInHip(leg, q);
          Vec3 q_ik;
          ASSERT_TRUE(model().inverseKinematics(leg, p, q_ik));
          // The hip branch with the foot below the hip axis is the one IK returns;
          // FK(IK(p)) = p always, and q itself comes back on that branch.
          EXPECT_LT((model().footPositionInHip(leg, q_ik) - p).norm(), 1e-9);
          const double h = 0.25 * std::cos(q[1]) + 0.25 * std::cos(q[1] + q[2]);
          if (h > 1e-3) {
            EXPECT_LT((q_ik - q).norm(), 1e-7) << "leg " << leg << " q " << q.transpose();
            ++checked;
          }
        }
  EXPECT_GT(checked, 500);
}

TEST(RobotModel, InverseKinematicsReportsUnreachable) {
  Vec3 q;
  EXPECT_FALSE(model().inverseKinematics(0, Vec3(0, -0.0868, -0.7), q));
  EXPECT_TRUE(q.allFinite());
}

TEST(RobotModel, ArmKinematicsAndJacobians) {
  const double L = model().config().arm.link_length_m;
  EXPECT_LT((model().gripperPositionInBody(0.0) - model().armMount() - Vec3(L, 0, 0)).norm(), 1e-12);
  EXPECT_LT(model().gripperPositionInBody(0.5).z(), model().armMount().z());  // q > 0 lowers it
  const BasePose pose{Vec3(0.4, -0.2, 0.38), Vec3(0.1, -0.2, 0.7)};
  const double h = 1e-6;
  for (double q = -1.2; q <= 1.9; q += 0.31) {
    const Vec3 nb = (model().gripperPositionInBody(q + h) - model().gripperPositionInBody(q - h)) / (2 * h);
    EXPECT_LT((model().armJacobianInBody(q) - nb).norm(), 1e-8);
    const Vec3 nw =
        (model().gripperPositionWorld(pose, q + h) - model().gripperPositionWorld(pose, q - h)) / (2 * h);
    EXPECT_LT((model().armJacobianWorld(pose, q) - nw).norm(), 1e-8);
  }
  const Vec3 g = model().gripperPositionWorld(pose, 0.3);
  EXPECT_LT((g - (pose.position_m + rotationFromEuler(pose.rpy_rad) * model().gripperPositionInBody(0.3))).norm(),
            1e-12);
}

TEST(RobotModel, ArmInverseKinematicsAndTorqueAtAPoint) {
  const BasePose pose{Vec3(0.4, -0.2, 0.38), Vec3(0.1, -0.2, 0.7)};
  // A reachable point (a gripper point) gives its own angle back, also off the link length.
  for (double q = -1.1; q <= 1.8; q += 0.29) {
    const Vec3 g = model().gripperPositionWorld(pose, q);
    EXPECT_NEAR(model().armAngleToward(pose, g), q, 1e-9);
    const Vec3 hinge = model().armHingeWorld(pose);
    EXPECT_NEAR(model().armAngleToward(pose, hinge + 1.7 * (g - hinge)), q, 1e-9);
    // At the gripper the torque of a force is J_arm^T f.
    const Vec3 f(3.0, -2.0, 70.0);
    EXPECT_NEAR(model().armTorqueForForceAt(pose, g, f), model().armJacobianWorld(pose, q).dot(f), 1e-9);
  }
  // Out of the joint range: clamped (straight up is q = -pi/2 < -1.2).
  const Vec3 up = model().armHingeWorld(pose) + rotationFromEuler(pose.rpy_rad) * Vec3(0.0, 0.0, 0.3);
  EXPECT_DOUBLE_EQ(model().armAngleToward(pose, up), model().config().arm.joint_min_rad);
  // A weight hanging below the hinge in the arm's plane needs no torque; ahead of it, a lifting one (q < 0 raises).
  const BasePose level{Vec3(0.0, 0.0, 0.4), Vec3::Zero()};
  const Vec3 hinge = model().armHingeWorld(level);
  EXPECT_NEAR(model().armTorqueForForceAt(level, hinge - Vec3(0, 0, 0.3), Vec3(0, 0, 80.0)), 0.0, 1e-12);
  EXPECT_NEAR(model().armTorqueForForceAt(level, hinge + Vec3(0.4, 0, -0.1), Vec3(0, 0, 80.0)), -32.0, 1e-9);
}

TEST(RobotModel, HipPositionsInWorld) {
  const BasePose pose{Vec3(1.0, 2.0, 0.4), Vec3(0.0, 0.2, M_PI / 2)};
  const auto hips = model().hipPositionsWorld(pose);
  // Yaw 90 deg: the front hips are at +y of the base; pitch raises the rear hips.
  EXPECT_GT(hips[0].y(), pose.position_m.y());
  EXPECT_GT(hips[2].z(), hips[0].z());
}

TEST(RobotModel, PayloadTorqueWithinActuatorRange) {
  // Issue 2: 8 kg at the gripper with the link horizontal must fit the actuator with margin.
  const auto& arm = model().config().arm;
  const double g = model().gravity();
  const double tau = 8.0 * g * arm.link_length_m + arm.link_mass_kg * g * 0.5 * arm.link_length_m;
  EXPECT_LT(tau, 0.75 * arm.actuator.torque_limit_nm);
}
