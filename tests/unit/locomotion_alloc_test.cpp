// The walking controller's 1 kHz path allocates nothing: 1000 ticks of
// WalkController::step on a fixed standing input (balance, then trot with
// lift-offs, touch-downs and MPC solves) under a counting global operator new.

#include <gtest/gtest.h>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/runtime/walk_controller.hpp"
#include "support/alloc_counter.hpp"

namespace locoman {
namespace {

CycleInput standingInput(const WalkController& walk, const RobotModel& model) {
  CycleInput in;
  for (int leg = 0; leg < kNumLegs; ++leg)
    for (int j = 0; j < kJointsPerLeg; ++j) in.q_rad[leg * 3 + j] = walk.standJoints(leg)[j];
  in.base.position_m = Vec3(0.0, 0.0, walk.config().start.default_height_m);
  in.base.valid = true;
  in.command.vx_mps = 0.5;
  in.command.yaw_rate_radps = 0.2;
  (void)model;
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

}  // namespace
}  // namespace locoman
