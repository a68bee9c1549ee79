// The estimator's health checks on hand-built inputs: an IMU dropout or a
// saturated reading is bridged for a while and then makes the estimate
// invalid; every leg rejected, or no contact at all (covariance beyond its
// bound), makes it invalid; a fault stays latched until reset().

#include <gtest/gtest.h>

#include <cmath>

#include "locoman/estimation/state_estimator.hpp"
#include "support/estimation_synthetic.hpp"

namespace locoman {
namespace {

class EstimationHealth : public ::testing::TestWithParam<EstimatorFilter> {};

std::string filterName(const ::testing::TestParamInfo<EstimatorFilter>& info) {
  return enumNames(info.param).nameOr(static_cast<int>(info.param), "unknown");
}

struct Standing {
  test::SyntheticRobot robot;
  StateEstimator est;
  explicit Standing(EstimatorFilter f) : est(test::estimationConfig(f), robot.model) {
    robot.start();
    est.reset(robot.readings());
    for (int i = 0; i < 500; ++i) est.update(robot.step());
  }
};

TEST_P(EstimationHealth, ShortImuDropoutIsBridged) {
  Standing s(GetParam());
  const int limit = s.est.config().health.max_imu_invalid_ticks;
  for (int i = 0; i + 1 < limit; ++i) {
    EstimatorInput in = s.robot.step();
    in.imu_valid = false;
    in.gyro_radps = Vec3(1e9, 0, 0);  // whatever an invalid reading holds, it is not used
    s.est.update(in);
    EXPECT_FALSE(s.est.state().health.imu_usable);
  }
  EXPECT_TRUE(s.est.estimate().valid);
  EXPECT_LT((s.est.estimate().position_m - s.robot.position_m).norm(), 1e-3);
  EXPECT_LT(s.est.estimate().velocity_mps.norm(), 1e-3);
  for (int i = 0; i < 100; ++i) s.est.update(s.robot.step());
  EXPECT_TRUE(s.est.estimate().valid);
  EXPECT_EQ(s.est.state().health.imu_invalid_ticks, 0);
}

TEST_P(EstimationHealth, LongImuDropoutInvalidates) {
  Standing s(GetParam());
  const int limit = s.est.config().health.max_imu_invalid_ticks;
  for (int i = 0; i < limit; ++i) {
    EstimatorInput in = s.robot.step();
    in.imu_valid = false;
    s.est.update(in);
  }
  EXPECT_FALSE(s.est.estimate().valid);
  EXPECT_EQ(s.est.state().health.fault, EstimatorFault::kImuLost);
  for (int i = 0; i < 100; ++i) s.est.update(s.robot.step());
  EXPECT_FALSE(s.est.estimate().valid) << "latched until reset";
  s.est.reset(s.robot.readings(), s.robot.position_m);
  EXPECT_TRUE(s.est.estimate().valid);
}

TEST_P(EstimationHealth, SaturatedReadingsAreNotUsed) {
  Standing s(GetParam());
  const EstimatorHealthConfig& h = s.est.config().health;
  EstimatorInput in = s.robot.step();
  in.gyro_radps.z() = h.gyro_saturation_radps;  // at full scale: clipped, the true rate unknown
  s.est.update(in);
  EXPECT_FALSE(s.est.state().health.imu_usable);
  in = s.robot.step();
  in.accel_mps2.x() = -h.accel_saturation_mps2;
  s.est.update(in);
  EXPECT_FALSE(s.est.state().health.imu_usable);
  EXPECT_EQ(s.est.state().health.imu_invalid_ticks, 2);
  EXPECT_LT(std::abs(s.est.estimate().rpy_rad.z()), 1e-6) << "the clipped rate did not turn the estimate";
  s.est.update(s.robot.step());
  EXPECT_TRUE(s.est.state().health.imu_usable);
  EXPECT_TRUE(s.est.estimate().valid);
}

TEST_P(EstimationHealth, EveryLegRejectedInvalidates) {
  Standing s(GetParam());
  const int limit = s.est.config().health.max_rejected_ticks;
  // The encoders say every foot runs backward at 1 m/s while the trunk stands:
  // no leg agrees with the prior (a broken encoder feed, or ice everywhere).
  for (int i = 0; i < limit + 5; ++i) {
    EstimatorInput in = s.robot.step();
    for (int j = 0; j < kNumLegJoints; ++j) in.qd_radps[j] = 20.0 * ((j % 3 == 1) ? 1.0 : 0.0);
    s.est.update(in);
    if (s.est.state().health.fault != EstimatorFault::kNone) break;
  }
  EXPECT_FALSE(s.est.estimate().valid);
  EXPECT_NE(s.est.state().health.fault, EstimatorFault::kNone);
}

TEST_P(EstimationHealth, NoContactForLongGrowsTheCovarianceBeyondItsBound) {
  Standing s(GetParam());
  bool became_invalid = false;
  for (int i = 0; i < 60000 && !became_invalid; ++i) {
    EstimatorInput in = s.robot.step();
    in.foot_force_n.fill(0.0);  // lifted off the ground (carried): nothing bounds the velocity
    s.est.update(in);
    became_invalid = !s.est.estimate().valid;
  }
  EXPECT_TRUE(became_invalid);
  EXPECT_EQ(s.est.state().health.fault, EstimatorFault::kCovarianceBound);
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_FALSE(s.est.contact()[leg]);
}

TEST_P(EstimationHealth, NonFiniteInputsAreCaught) {
  Standing s(GetParam());
  EstimatorInput in = s.robot.step();
  in.q_rad[4] = std::nan("");
  s.est.update(in);
  EXPECT_FALSE(s.est.estimate().valid);
  EXPECT_EQ(s.est.state().health.fault, EstimatorFault::kNonFinite);
}

INSTANTIATE_TEST_SUITE_P(BothFilters, EstimationHealth,
                         ::testing::Values(EstimatorFilter::kInvariantEkf, EstimatorFilter::kLinearKf), filterName);

}  // namespace
}  // namespace locoman
