// The walking controller's 1 kHz path allocates nothing: 1000 ticks of
// WalkController::step on a fixed standing input (balance, then trot with
// lift-offs, touch-downs and MPC solves) under a counting global operator new;
// the same for a GoalController whose goal has body references and a
// manipulation force, with the arm driver.

#include <gtest/gtest.h>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/runtime/core_controller.hpp"
#include "locoman/runtime/walk_controller.hpp"
#include "support/alloc_counter.hpp"
#include "support/standing_sensors.hpp"

namespace locoman {
namespace {

CycleInput standingInput(const WalkController& walk, const RobotModel& model) {
  CycleInput in;
  for (int leg = 0; leg < kNumLegs; ++leg)
    for (int j = 0; j < kJointsPerLeg; ++j) in.q_rad[leg * 3 + j] = walk.standJoints(leg)[j];
  test::setStandingSensors(in, model);
  in.command.vx_mps = 0.5;
  in.command.yaw_rate_radps = 0.2;
  return in;
}

TEST(LocomotionAlloc, ThousandTicksOfStepAllocateNothing) {
  const RobotModel model(loadRobotConfig("config/robot/aliengo.yaml"));
  LocomotionConfig loco = loadLocomotionConfig("config/controller/locomotion.yaml");
  loco.start.stand_up_ticks = 50;  // reach balance and the trot inside the 1000 ticks
  loco.start.balance_ticks = 100;
  const MpcConfig mpc = loadMpcConfig("config/controller/mpc.yaml");
  WalkController walk(model, loco, mpc);
  CycleInput in = standingInput(walk, model);
  CycleOutput out;

  long on_solve_ticks = 0, on_other_ticks = 0;
  std::uint32_t solves = 0;
  int liftoffs = 0, phases_seen = 0;
  int last_phase = -1;
  for (std::uint64_t t = 0; t < 1000; ++t) {
    in.tick = t;
    const long before = test::allocationCount();
    walk.step(in, out);
    const long n = test::allocationCount() - before;
    if (out.diag.mpc.solves != solves) {
      on_solve_ticks += n;
      solves = out.diag.mpc.solves;
    } else {
      on_other_ticks += n;
    }
    for (int leg = 0; leg < kNumLegs; ++leg) liftoffs += walk.gait().liftedOff(leg) ? 1 : 0;
    if (out.phase != last_phase) ++phases_seen;
    last_phase = out.phase;
  }
  // The run really covered the paths: stand-up, balance, walking, solves, swings.
  EXPECT_EQ(phases_seen, 3);
  EXPECT_GE(solves, 25u);
  EXPECT_GE(liftoffs, 8);
  EXPECT_EQ(on_other_ticks, 0) << "allocations on ticks without an MPC solve";
  EXPECT_EQ(on_solve_ticks, 0) << "allocations on MPC solve ticks (" << solves << " solves)";
}

TEST(LocomotionAlloc, WithTheArmDriverStepped) {
  const RobotModel model(loadRobotConfig("config/robot/aliengo.yaml"));
  LocomotionConfig loco = loadLocomotionConfig("config/controller/locomotion.yaml");
  loco.start.stand_up_ticks = 50;
  loco.start.balance_ticks = 100;
  const MpcConfig mpc = loadMpcConfig("config/controller/mpc.yaml");
  const ArmDriverConfig arm = loadArmDriverConfig("config/arm/driver.yaml");
  WalkController walk(model, loco, mpc, &arm);
  CycleInput in = standingInput(walk, model);
  CycleOutput out;
  std::uint32_t frames = 0;
  const long before = test::allocationCount();
  for (std::uint64_t t = 0; t < 1000; ++t) {
    in.tick = t;
    walk.step(in, out);
    frames += static_cast<std::uint32_t>(out.can_tx.size());
  }
  EXPECT_EQ(test::allocationCount() - before, 0);
  EXPECT_GT(frames, 0u);
}

TEST(LocomotionAlloc, GoalWithManipulationForceAndBodyReferences) {
  const RobotModel model(loadRobotConfig("config/robot/aliengo.yaml"));
  LocomotionConfig loco = loadLocomotionConfig("config/controller/locomotion.yaml");
  loco.start.stand_up_ticks = 50;
  loco.start.balance_ticks = 100;
  const MpcConfig mpc = loadMpcConfig("config/controller/mpc.yaml");
  const ArmDriverConfig arm = loadArmDriverConfig("config/arm/driver.yaml");
  GoalController ctrl(model, loco, mpc, &arm);
  LocomotionGoal goal;
  goal.mode = LocomotionMode::kVelocity;
  goal.vx_mps = 0.3;
  BodyReference b;
  b.height_m = 0.36;
  b.pitch_rad = 0.05;
  b.roll_rad = -0.02;
  b.offset_x_m = 0.03;
  goal.setBodyReference(b);
  goal.setManipulationForce(Vec3(0.0, 0.0, -29.43));
  goal.arm.hold = false;
  goal.arm.q_rad = 0.5;
  ctrl.setGoal(goal);
  ctrl.setGripper(GripperCommand::kClose);
  CycleInput in;
  for (int leg = 0; leg < kNumLegs; ++leg)
    for (int j = 0; j < kJointsPerLeg; ++j) in.q_rad[leg * 3 + j] = ctrl.standJoints(leg)[j];
  test::setStandingSensors(in, model);
  CycleOutput out;
  int liftoffs = 0;
  const long before = test::allocationCount();
  for (std::uint64_t t = 0; t < 1000; ++t) {
    in.tick = t;
    ctrl.step(in, out);
    for (int leg = 0; leg < kNumLegs; ++leg) liftoffs += ctrl.gait().liftedOff(leg) ? 1 : 0;
  }
  EXPECT_EQ(test::allocationCount() - before, 0);
  EXPECT_GE(out.diag.mpc.solves, 25u);
  EXPECT_GE(liftoffs, 8);
  EXPECT_TRUE(ctrl.lastMpcInput().has_manipulation_force);
  EXPECT_EQ(out.gripper, GripperCommand::kClose);
  EXPECT_FALSE(out.arm_command.hold);
}

}  // namespace
}  // namespace locoman
