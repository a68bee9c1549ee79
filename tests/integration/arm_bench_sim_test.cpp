// The arm bench (ArmBenchController) end to end in simulated time: the
// driver's frames go over the virtual bus to the simulated motor, whose torque
// drives the ODE arm rig. The same default trajectory as `locoman arm`.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hil/arm_bench_controller.hpp"
#include "locoman/arm/arm_trajectory.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/config/robot_config.hpp"
#include "sim/arm_rig.hpp"
#include "sim/can_arm_plant.hpp"

namespace locoman {
namespace {

struct BenchRun {
  bool succeeded = false;
  double rms = 0.0, max_err = 0.0;
  ArmDiagnostics diag;
  std::uint64_t ticks = 0;
  double final_q = 0.0;
};

BenchRun runBench(double payload_kg, const sim::SimMotorFaults* fault_at_5s = nullptr) {
  const MotorModel model = loadMotorModel("config/arm/motors/ak10-9.yaml");
  const RobotConfig robot = loadRobotConfig("config/robot/aliengo.yaml");
  ArmDriverConfig dc = loadArmDriverConfig("config/arm/driver.yaml");
  dc.reply_format = model.firmware.reply_format;
  dc.zero_silent_ticks = model.firmware.zero_silent_ms;
  const ArmTrajectory traj =
      loadArmTrajectory("config/arm/trajectory.yaml", model.actuator.p_min_rad, model.actuator.p_max_rad);
  hil::ArmBenchController bench(model.actuator, dc, traj);
  sim::CanArmPlant plant(model, model.actuator, 0.001);
  sim::ArmRig rig(sim::armRigConfigFromRobot(robot, payload_kg, model.physics.rotor_inertia_kgm2));
  CycleInput in;
  CycleOutput out;
  BenchRun r;
  for (std::uint64_t t = 0; t < bench.maxTicks() && bench.phase() != hil::BenchPhase::kDone; ++t) {
    in = CycleInput{};
    in.tick = t;
    plant.collectReplies(t, in.can_rx);
    bench.step(in, out);
    plant.onControllerFrames(t, out.can_tx);
    rig.step(plant.jointTorque(t, rig.q(), rig.qd()), 0.001);
    if (fault_at_5s && t == 5000) plant.motor().setFaults(*fault_at_5s);
    r.ticks = t + 1;
  }
  r.succeeded = bench.succeeded();
  r.rms = bench.metrics().rms();
  r.max_err = bench.metrics().max_abs_error_rad;
  r.diag = bench.driver().diagnostics();
  r.final_q = rig.q();
  return r;
}

TEST(ArmBenchSim, DefaultTrajectoryTracksWithinTwoCentiradians) {
  const BenchRun r = runBench(0.0);
  std::printf("bench in sim: %llu ticks, tracking RMS %.5f rad, max %.5f rad, %u replies, %u missed\n",
              static_cast<unsigned long long>(r.ticks), r.rms, r.max_err, r.diag.replies_ok, r.diag.replies_missed);
  EXPECT_TRUE(r.succeeded);
  EXPECT_LT(r.rms, 0.02);
  EXPECT_LT(r.max_err, 0.05);
  EXPECT_EQ(r.diag.replies_missed, 0u);
  EXPECT_EQ(r.diag.fault_flags, 0u);
  EXPECT_EQ(r.diag.zeroings, 1u);
  EXPECT_GT(r.diag.replies_ok, 9000u);  // about 10 s at 1 kHz
  EXPECT_EQ(r.diag.state, static_cast<int>(ArmState::kDisabled));
  EXPECT_NEAR(r.final_q, M_PI / 2, 0.05);  // back down, hanging
}

TEST(ArmBenchSim, HeavierPayloadStillCompletesWithLargerError) {
  const BenchRun light = runBench(0.0);
  const BenchRun heavy = runBench(3.0);
  std::printf("3 kg payload: tracking RMS %.5f rad, max %.5f rad\n", heavy.rms, heavy.max_err);
  EXPECT_TRUE(heavy.succeeded);
  EXPECT_GT(heavy.rms, light.rms);  // no gravity feed-forward: a heavier arm sags more
  EXPECT_EQ(heavy.diag.replies_missed, 0u);
}

TEST(ArmBenchSim, MotorFaultMidTrajectoryStopsTheBench) {
  sim::SimMotorFaults f;
  f.forced_error = static_cast<std::uint8_t>(mit::MotorError::kOverCurrent);
  const BenchRun r = runBench(0.0, &f);
  EXPECT_FALSE(r.succeeded);
  EXPECT_EQ(r.diag.fault_flags, kArmFaultMotorError);
  EXPECT_EQ(r.diag.state, static_cast<int>(ArmState::kDisabled));  // disabled after the fault
  EXPECT_LT(r.ticks, 5100u);
}

}  // namespace
}  // namespace locoman
