// Both filters on hand-built inputs (support/estimation_synthetic.hpp): a
// robot standing still (no drift; the invariant EKF learns the IMU biases),
// trotting at a constant velocity (the velocity estimate converges from a
// wrong start), and a stance foot slipping (the innovation gate rejects it).

#include <gtest/gtest.h>

#include <cmath>

#include "locoman/core/rotation.hpp"
#include "locoman/estimation/state_estimator.hpp"
#include "support/estimation_synthetic.hpp"

namespace locoman {
namespace {

class EstimationFilters : public ::testing::TestWithParam<EstimatorFilter> {};

std::string filterName(const ::testing::TestParamInfo<EstimatorFilter>& info) {
  return enumNames(info.param).nameOr(static_cast<int>(info.param), "unknown");
}

TEST_P(EstimationFilters, StandingStillDoesNotDrift) {
  test::SyntheticRobot robot;
  robot.rpy_rad = Vec3(0.05, -0.03, 0.4);
  robot.start();
  StateEstimator est(test::estimationConfig(GetParam()), robot.model);
  est.reset(robot.readings());
  EXPECT_NEAR(est.estimate().position_m.z(), robot.height_m, 1e-3) << "height from leg kinematics at reset";
  for (int i = 0; i < 10000; ++i) est.update(robot.step());
  const BaseStateEstimate& b = est.estimate();
  EXPECT_TRUE(b.valid);
  EXPECT_LT((b.position_m - robot.position_m).norm(), 1e-3);
  EXPECT_LT(b.velocity_mps.norm(), 1e-3);
  EXPECT_LT((b.rpy_rad - robot.rpy_rad).cwiseAbs().maxCoeff(), 1e-3);
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_TRUE(est.contact()[leg]) << leg;
  EXPECT_EQ(est.state().health.rejected_measurements, 0u);
}

TEST_P(EstimationFilters, VelocityConvergesWhileTrotting) {
  test::SyntheticRobot robot;
  robot.trot = true;
  robot.velocity_mps = Vec3(0.5, 0.1, 0.0);
  robot.start();
  StateEstimator est(test::estimationConfig(GetParam()), robot.model);
  est.reset(robot.readings());  // starts believing it stands still
  EXPECT_LT(est.estimate().velocity_mps.norm(), 1e-9);
  double worst_late = 0.0;
  Vec3 err_at_2s = Vec3::Zero();
  for (int i = 0; i < 4000; ++i) {
    est.update(robot.step());
    if (i == 1999) err_at_2s = est.estimate().position_m - robot.position_m;
    if (i >= 2000) worst_late = std::max(worst_late, (est.estimate().velocity_mps - robot.velocity_mps).norm());
  }
  EXPECT_TRUE(est.estimate().valid);
  EXPECT_LT(worst_late, 0.02) << "velocity error after 2 s";
  // Over the last 2 s (1 m): the horizontal drift stays small (the linear KF drifts ~2 %: its swing
  // feet lag the kinematics at touch-down, docs/estimation.md), the height right.
  const Vec3 err = est.estimate().position_m - robot.position_m - err_at_2s;
  EXPECT_LT(std::hypot(err.x(), err.y()), 0.03);
  EXPECT_LT(std::abs(est.estimate().position_m.z() - robot.position_m.z()), 0.005);
  // The trot's stance pairs are the contact decisions.
  const EstimatorInput in = robot.readings();
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(est.contact()[leg], in.scheduled_contact[leg]) << leg;
}

TEST_P(EstimationFilters, GateRejectsASlippingFoot) {
  test::SyntheticRobot robot;
  robot.start();
  StateEstimator est(test::estimationConfig(GetParam()), robot.model);
  est.reset(robot.readings());
  for (int i = 0; i < 1000; ++i) est.update(robot.step());
  robot.slip_mps[1] = Vec3(0.4, 0.2, 0.0);  // the front-left foot slides for 0.3 s
  int rejected = 0;
  double worst_velocity = 0.0;
  for (int i = 0; i < 300; ++i) {
    est.update(robot.step());
    rejected += est.state().health.gate.rejected[1] ? 1 : 0;
    for (int leg : {0, 2, 3}) EXPECT_FALSE(est.state().health.gate.rejected[leg]) << "tick " << i << " leg " << leg;
    worst_velocity = std::max(worst_velocity, est.estimate().velocity_mps.norm());
  }
  EXPECT_GT(rejected, 250) << "the slipping leg fails the gate";
  EXPECT_LT(worst_velocity, 0.05) << "the slip barely moves the estimate";
  EXPECT_TRUE(est.estimate().valid) << "three good legs keep the estimate valid";
  EXPECT_LT((est.estimate().position_m - robot.position_m).norm(), 0.01);
}

TEST(EstimationInvariantEkf, LearnsTheImuBiasesStandingStill) {
  test::SyntheticRobot robot;
  robot.gyro_bias_radps = Vec3(0.01, -0.008, 0.005);
  robot.accel_bias_mps2 = Vec3(0.0, 0.0, 0.1);
  robot.start();
  StateEstimator est(test::estimationConfig(EstimatorFilter::kInvariantEkf), robot.model);
  est.reset(robot.readings());
  for (int i = 0; i < 20000; ++i) est.update(robot.step());
  const EstimatorOutput& o = est.output();
  // Roll and pitch rate biases through gravity, the yaw rate's (slower) through the fixed feet.
  EXPECT_LT((o.gyro_bias_radps - robot.gyro_bias_radps).head<2>().norm(), 1e-3) << o.gyro_bias_radps.transpose();
  EXPECT_LT(std::abs(o.gyro_bias_radps.z() - robot.gyro_bias_radps.z()), 1.5e-3) << o.gyro_bias_radps.transpose();
  EXPECT_NEAR(o.accel_bias_mps2.z(), 0.1, 0.01);
  EXPECT_LT(o.base.velocity_mps.norm(), 2e-3);
  EXPECT_LT(std::abs(o.base.rpy_rad.z()), 0.02) << "yaw does not run away with the gyro's z bias (0.1 rad in 20 s)";
  EXPECT_LT(o.base.rpy_rad.head<2>().cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_TRUE(o.base.valid);
}

TEST(EstimationLinearKf, TakesTheAttitudeFromTheImu) {
  test::SyntheticRobot robot;
  robot.rpy_rad = Vec3(0.1, 0.05, -1.0);
  robot.start();
  StateEstimator est(test::estimationConfig(EstimatorFilter::kLinearKf), robot.model);
  est.reset(robot.readings());
  est.update(robot.step());
  EXPECT_LT((est.estimate().rpy_rad - robot.rpy_rad).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(est.output().attitude_sigma_rad, Vec3::Zero());
}

INSTANTIATE_TEST_SUITE_P(BothFilters, EstimationFilters,
                         ::testing::Values(EstimatorFilter::kInvariantEkf, EstimatorFilter::kLinearKf), filterName);

}  // namespace
}  // namespace locoman
