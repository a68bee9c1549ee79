// WalkController on synthetic inputs (no simulator): phase sequence, stand-up
// interpolation, bad inputs, stop command, arm driver stepping, determinism.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/runtime/walk_controller.hpp"
#include "support/standing_sensors.hpp"

namespace locoman {
namespace {

struct Fixture {
  RobotModel model{loadRobotConfig("config/robot/aliengo.yaml")};
  LocomotionConfig loco = loadLocomotionConfig("config/controller/locomotion.yaml");
  MpcConfig mpc = loadMpcConfig("config/controller/mpc.yaml");

  Fixture() {
    loco.start.stand_up_ticks = 100;
    loco.start.balance_ticks = 100;
  }
  CycleInput standing(const WalkController& w) const {
    CycleInput in;
    for (int leg = 0; leg < kNumLegs; ++leg)
      for (int j = 0; j < kJointsPerLeg; ++j) in.q_rad[leg * 3 + j] = w.standJoints(leg)[j];
    test::setStandingSensors(in, model);
    return in;
  }
};

TEST(WalkController, PhasesStandUpBalanceWalk) {
  Fixture f;
  WalkController w(f.model, f.loco, f.mpc);
  CycleInput in = f.standing(w);
  // Start from a different (crouched) joint set: the stand-up ramps from it.
  for (int leg = 0; leg < kNumLegs; ++leg) {
    in.q_rad[leg * 3 + 1] += 0.3;
    in.q_rad[leg * 3 + 2] -= 0.5;
  }
  const LegJointArray q_start = in.q_rad;
  CycleOutput out;
  double balance_fz = 0.0;
  for (std::uint64_t t = 0; t < 400; ++t) {
    in.tick = 1000 + t;  // the controller counts from its first tick
    w.step(in, out);
    if (t == 0) {
      EXPECT_EQ(out.phase, WalkController::kStandUp);
      for (int i = 0; i < kNumLegJoints; ++i) EXPECT_NEAR(out.joints[i].q_des_rad, q_start[i], 1e-12);
      EXPECT_GT(out.joints[1].kp_nm_per_rad, 0.0);
    }
    if (t == 99) {
      for (int leg = 0; leg < kNumLegs; ++leg)
        EXPECT_NEAR(out.joints[leg * 3 + 2].q_des_rad, w.standJoints(leg)[2], 1e-3);
      // The joints stay as they were: a jump to the standing joints would be a trunk moving
      // 0.4 m/s up to the estimator (leg kinematics), which the MPC then would not push.
    }
    if (t == 150) {
      EXPECT_EQ(out.phase, WalkController::kBalance);
      EXPECT_EQ(w.gait().gait(), GaitType::kStand);
      EXPECT_EQ(out.joints[1].kp_nm_per_rad, 0.0);  // torque control from the MPC forces
      EXPECT_EQ(out.diag.loco.stance_mask, 0xFu);
      for (int leg = 0; leg < kNumLegs; ++leg) balance_fz += w.lastPlan().foot_force_world_n[leg].z();
    }
    if (t == 399) {
      EXPECT_EQ(out.phase, WalkController::kWalking);
      EXPECT_EQ(w.gait().gait(), GaitType::kTrot);
    }
  }
  EXPECT_EQ(out.diag.estimation.valid, 1u) << "estimator fault " << static_cast<int>(w.estimation().estimator().state().health.fault);
  EXPECT_GT(out.diag.mpc.solves, 8u);
  EXPECT_EQ(out.diag.mpc.failures, 0u);
  // Standing balance: the planned forces carry the weight.
  EXPECT_GT(balance_fz, 0.5 * f.model.totalMass() * f.model.gravity());
  for (const JointCommand& c : out.joints) {
    EXPECT_TRUE(std::isfinite(c.tau_ff_nm));
    EXPECT_LE(std::abs(c.tau_ff_nm), 44.4 + 1e-9);
  }
}

TEST(WalkController, InvalidEstimateHoldsJointsAndIsCounted) {
  Fixture f;
  WalkController w(f.model, f.loco, f.mpc);
  CycleInput in = f.standing(w);
  CycleOutput out;
  // The IMU is lost from tick 150: after health.max_imu_invalid_ticks (50) the estimator
  // declares its estimate invalid (latched) and the controller holds the joints.
  for (std::uint64_t t = 0; t < 300; ++t) {
    in.tick = t;
    in.imu.valid = t < 150;
    w.step(in, out);
  }
  EXPECT_EQ(out.phase, WalkController::kHoldNoEstimate);
  EXPECT_EQ(out.diag.estimation.valid, 0u);
  EXPECT_EQ(out.diag.loco.invalid_estimate_ticks, 300u - 150u - 50u + 1u);  // invalid from the 50th lost reading on
  for (int leg = 0; leg < kNumLegs; ++leg)
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(out.joints[leg * 3 + j].q_des_rad, w.standJoints(leg)[j], 1e-12);
      EXPECT_GT(out.joints[leg * 3 + j].kp_nm_per_rad, 0.0);
    }
  // The estimate stays invalid (latched) when the IMU returns: the hold goes on.
  in.imu.valid = true;
  in.tick = 300;
  w.step(in, out);
  EXPECT_EQ(out.phase, WalkController::kHoldNoEstimate);
  EXPECT_EQ(out.diag.loco.invalid_estimate_ticks, 102u);
}

TEST(WalkController, NonFiniteAndExcessiveCommandsAreSafe) {
  Fixture f;
  WalkController w(f.model, f.loco, f.mpc);
  CycleInput in = f.standing(w);
  CycleOutput out;
  in.command.vx_mps = std::nan("");
  in.command.vy_mps = 50.0;
  in.command.yaw_rate_radps = -1e9;
  for (std::uint64_t t = 0; t < 4000; ++t) {
    in.tick = t;
    w.step(in, out);
  }
  EXPECT_EQ(w.filteredCommand().x(), 0.0);
  EXPECT_NEAR(w.filteredCommand().y(), f.loco.start.max_speed_mps, 1e-9);
  EXPECT_NEAR(w.filteredCommand().z(), -f.loco.start.max_yaw_rate_radps, 1e-9);
  for (const JointCommand& c : out.joints) EXPECT_TRUE(std::isfinite(c.tau_ff_nm));
}

TEST(WalkController, StopCommandReturnsToStandAtASafeTick) {
  Fixture f;
  WalkController w(f.model, f.loco, f.mpc);
  CycleInput in = f.standing(w);
  CycleOutput out;
  std::uint64_t t = 0;
  for (; t < 500; ++t) {
    in.tick = t;
    w.step(in, out);
  }
  ASSERT_EQ(w.gait().gait(), GaitType::kTrot);
  in.command.stop = true;
  bool stood = false;
  for (; t < 1000 && !stood; ++t) {
    in.tick = t;
    w.step(in, out);
    stood = w.gait().gait() == GaitType::kStand;
  }
  EXPECT_TRUE(stood);
  EXPECT_EQ(out.diag.loco.stance_mask, 0xFu);
}

TEST(WalkController, PauseStandsUntilResumed) {
  Fixture f;
  WalkController w(f.model, f.loco, f.mpc);
  CycleInput in = f.standing(w);
  in.command.vx_mps = 0.5;
  CycleOutput out;
  std::uint64_t t = 0;
  for (; t < 600; ++t) {
    in.tick = t;
    w.step(in, out);
  }
  ASSERT_EQ(w.gait().gait(), GaitType::kTrot);
  in.command.pause = true;
  for (; t < 1600; ++t) {
    in.tick = t;
    w.step(in, out);
  }
  EXPECT_EQ(w.gait().gait(), GaitType::kStand);
  EXPECT_EQ(w.filteredCommand(), Vec3::Zero());
  EXPECT_EQ(w.goal().mode, LocomotionMode::kStand);
  in.command.pause = false;  // a level: resumes
  for (; t < 2200; ++t) {
    in.tick = t;
    w.step(in, out);
  }
  EXPECT_EQ(w.gait().gait(), GaitType::kTrot);
  EXPECT_GT(w.filteredCommand().x(), 0.4);
}

TEST(WalkController, StepsTheArmDriver) {
  Fixture f;
  const ArmDriverConfig arm = loadArmDriverConfig("config/arm/driver.yaml");
  WalkController w(f.model, f.loco, f.mpc, &arm);
  ASSERT_NE(w.armDriver(), nullptr);
  CycleInput in = f.standing(w);
  CycleOutput out;
  int frames = 0;
  for (std::uint64_t t = 0; t < 20; ++t) {
    in.tick = t;
    w.step(in, out);
    frames += static_cast<int>(out.can_tx.size());
  }
  // Enabling sends frames to the motor (no motor answers here, so it later faults).
  EXPECT_GT(frames, 0);
  EXPECT_GT(out.diag.arm.frames_sent, 0u);
  // The command handed to the driver is in the record: enabled, holding.
  EXPECT_TRUE(out.arm_command.enable);
  EXPECT_TRUE(out.arm_command.hold);
  EXPECT_EQ(out.gripper, GripperCommand::kKeep);
}

TEST(WalkController, RejectsMpcStepThatIsNotWholeTicks) {
  Fixture f;
  f.mpc.dt_s = 0.0505;
  EXPECT_THROW(WalkController(f.model, f.loco, f.mpc), Error);
}

TEST(WalkController, SameInputsGiveSameOutputBits) {
  Fixture f;
  WalkController a(f.model, f.loco, f.mpc), b(f.model, f.loco, f.mpc);
  CycleInput in = f.standing(a);
  in.command.vx_mps = 0.4;
  CycleOutput oa, ob;
  for (std::uint64_t t = 0; t < 600; ++t) {
    in.tick = t;
    in.imu.accel_mps2.x() = 0.01 * static_cast<double>(t % 17);
    a.step(in, oa);
    b.step(in, ob);
    for (int i = 0; i < kNumLegJoints; ++i)
      ASSERT_EQ(std::memcmp(&oa.joints[i], &ob.joints[i], sizeof(JointCommand)), 0) << t << " " << i;
  }
}

}  // namespace
}  // namespace locoman
