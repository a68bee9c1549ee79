// Issue 18, item 19: whatever ends an arm run, the last frames on the bus are
// the disable sequence (zero command, then exit motor mode FD), repeated a
// configured number of times (counted in ticks) while the motor does not
// answer, and the driver says whether the exit was acknowledged. On the
// in-process virtual bus with the simulated motor, replies dropped after N
// ticks.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "hil/arm_bench_controller.hpp"
#include "locoman/arm/arm_driver.hpp"
#include "locoman/arm/arm_trajectory.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"
#include "sim/arm_rig.hpp"
#include "sim/can_arm_plant.hpp"
#include "support/motor_frames.hpp"
#include "support/program_runner.hpp"

namespace locoman {
namespace {

bool isSpecial(const CanFrame& f, mit::SpecialFrame k) {
  mit::SpecialFrame got;
  return mit::isSpecialFrame(f, got) && got == k;
}

bool isZeroCommand(const ActuatorConfig& a, const CanFrame& f) {
  return f == mit::packCommand(a, mit::MotorCommand{}).frame;
}

/// "zero", "FD", "FC", "FE" or "cmd" for each frame.
std::string kinds(const ActuatorConfig& a, const std::vector<CanFrame>& frames, std::size_t last_n) {
  std::string s;
  for (std::size_t i = frames.size() > last_n ? frames.size() - last_n : 0; i < frames.size(); ++i) {
    const CanFrame& f = frames[i];
    const char* k = isZeroCommand(a, f)                                    ? "zero"
                    : isSpecial(f, mit::SpecialFrame::kExitMotorMode)      ? "FD"
                    : isSpecial(f, mit::SpecialFrame::kEnterMotorMode)     ? "FC"
                    : isSpecial(f, mit::SpecialFrame::kSetZero)            ? "FE"
                                                                           : "cmd";
    s += (s.empty() ? "" : " ") + std::string(k);
  }
  return s;
}

/// The bench against the simulated motor on the virtual bus, every frame it sends recorded.
struct BenchRun {
  enum class End { kNormal, kRepliesDropped, kStop };

  explicit BenchRun(End end, std::uint64_t at_tick = 1500) {
    const MotorModel model = loadMotorModel("config/arm/motors/ak10-9.yaml");
    actuator = model.actuator;
    const RobotConfig robot = loadRobotConfig("config/robot/aliengo.yaml");
    ArmDriverConfig dc = loadArmDriverConfig("config/arm/driver.yaml");
    dc.reply_format = model.firmware.reply_format;
    exit_attempts = dc.exit_attempts;
    // A short trajectory without zeroing: the run is about its end.
    const ArmTrajectory traj = loadArmTrajectoryFromString(
        "gains:\n  kp_nm_per_rad: 200\n  kd_nms_per_rad: 3\nzero_first: false\nsettle_s: 0.2\nhold_s: 0.2\n"
        "waypoints:\n  - [0.0, 0.0]\n  - [1.5, -0.5]\n  - [2.0, -0.5]\n",
        "short.yaml", model.actuator);
    hil::ArmBenchController bench(model.actuator, dc, traj);
    sim::CanArmPlant plant(model, model.actuator, 0.001);
    sim::ArmRig rig(sim::armRigConfigFromRobot(robot, 0.0, model.physics.rotor_inertia_kgm2));
    CycleInput in;
    CycleOutput out;
    for (std::uint64_t t = 0; t < bench.maxTicks() && bench.phase() != hil::BenchPhase::kDone; ++t) {
      if (end == End::kRepliesDropped && t == at_tick) {
        CanEndpointFaults f;
        f.tx.drop_every_n = 1;  // every reply of the motor is lost on the bus from now on
        plant.bus().setFaults(sim::CanArmPlant::kMotorEndpoint, f);
      }
      in = CycleInput{};
      in.tick = t;
      in.command.stop = end == End::kStop && t >= at_tick;
      plant.collectReplies(t, in.can_rx);
      bench.step(in, out);
      for (const CanFrame& f : out.can_tx) sent.push_back(f);
      plant.onControllerFrames(t, out.can_tx);
      rig.step(plant.jointTorque(t, rig.q(), rig.qd()), 0.001);
      ticks = t + 1;
    }
    // A few more ticks with the bench done: it sends nothing after the sequence.
    for (std::uint64_t t = ticks; t < ticks + 20; ++t) {
      in = CycleInput{};
      in.tick = t;
      plant.collectReplies(t, in.can_rx);
      bench.step(in, out);
      for (const CanFrame& f : out.can_tx) sent.push_back(f);
      plant.onControllerFrames(t, out.can_tx);
    }
    done = bench.phase() == hil::BenchPhase::kDone;
    succeeded = bench.succeeded();
    failure = bench.failure();
    state = bench.driver().state();
    faults = bench.driver().faults();
    exit_frames = bench.driver().exitFrames();
    exit_acknowledged = bench.driver().exitAcknowledged();
    motor_mode = plant.motor().motorMode();
  }

  ActuatorConfig actuator;
  int exit_attempts = 0;
  std::vector<CanFrame> sent;
  std::uint64_t ticks = 0;
  bool done = false, succeeded = false, exit_acknowledged = false, motor_mode = true;
  std::string failure;
  ArmState state = ArmState::kEnabled;
  std::uint32_t faults = 0;
  int exit_frames = 0;
};

TEST(ArmShutdown, EndOfTrajectoryEndsWithAnAcknowledgedExit) {
  const BenchRun r(BenchRun::End::kNormal);
  EXPECT_TRUE(r.succeeded) << r.failure;
  EXPECT_EQ(kinds(r.actuator, r.sent, 2), "zero FD");
  EXPECT_EQ(r.exit_frames, 1);
  EXPECT_TRUE(r.exit_acknowledged);
  EXPECT_EQ(r.state, ArmState::kDisabled);
  EXPECT_FALSE(r.motor_mode);
}

TEST(ArmShutdown, RepliesDroppedAfterNTicksEndWithTheRepeatedDisableSequence) {
  const BenchRun r(BenchRun::End::kRepliesDropped, 1500);
  ASSERT_TRUE(r.done);
  EXPECT_FALSE(r.succeeded);
  EXPECT_EQ(r.failure, "fault");
  EXPECT_EQ(r.faults, kArmFaultCommLost);
  // Latched comm_timeout_ticks after the drop, then the disable sequence: the run ends within a few ticks.
  EXPECT_GT(r.ticks, 1505u);
  EXPECT_LT(r.ticks, 1530u);
  ASSERT_EQ(r.exit_attempts, 3);  // config/arm/driver.yaml
  // Unanswered, the whole sequence goes out exit_attempts times: the last frames on the bus.
  EXPECT_EQ(kinds(r.actuator, r.sent, 7), "cmd zero FD zero FD zero FD");
  EXPECT_EQ(r.exit_frames, 3);
  EXPECT_FALSE(r.exit_acknowledged);
  EXPECT_EQ(r.state, ArmState::kDisabled);
  // The motor received them (only its replies were lost): it left motor mode.
  EXPECT_FALSE(r.motor_mode);
}

TEST(ArmShutdown, StopRequestEndsWithTheDisableSequence) {
  const BenchRun r(BenchRun::End::kStop, 1200);
  ASSERT_TRUE(r.done);
  EXPECT_EQ(r.failure, "stop requested");
  EXPECT_EQ(kinds(r.actuator, r.sent, 3), "cmd zero FD");
  EXPECT_TRUE(r.exit_acknowledged);
  EXPECT_FALSE(r.motor_mode);
}

// The driver alone, tick by tick: the retries are counted in ticks (no clock).
TEST(ArmShutdown, DriverRepeatsTheSequenceTickByTick) {
  const MotorModel model = loadMotorModel("config/arm/motors/ak10-9.yaml");
  ArmDriverConfig dc = loadArmDriverConfig("config/arm/driver.yaml");
  dc.exit_attempts = 2;
  ArmDriver d(model.actuator, dc);
  sim::CanArmPlant plant(model, model.actuator, 0.001);
  ArmCommand cmd;
  cmd.enable = true;
  cmd.hold = true;
  CanFrameList rx, tx;
  ArmDiagnostics diag;
  std::uint64_t t = 0;
  auto step = [&] {
    rx.clear();
    tx.clear();
    plant.collectReplies(t, rx);
    d.step(t, rx, cmd, tx, diag);
    plant.onControllerFrames(t, tx);
    plant.jointTorque(t, 0.0, 0.0);
    ++t;
    return tx.empty() ? std::string("-") : kinds(model.actuator, {tx[0]}, 1);
  };
  for (int i = 0; i < 20; ++i) step();
  ASSERT_EQ(d.state(), ArmState::kEnabled);
  sim::SimMotorFaults silent;
  silent.silent = true;  // acts on frames, never answers
  plant.motor().setFaults(silent);
  cmd.enable = false;
  std::string seq;
  for (int i = 0; i < 8; ++i) seq += (seq.empty() ? "" : " ") + step();
  EXPECT_EQ(seq, "zero FD zero FD - - - -");
  EXPECT_EQ(d.state(), ArmState::kDisabled);
  EXPECT_EQ(d.exitFrames(), 2);
  EXPECT_FALSE(d.exitAcknowledged());
  // A motor that answers acknowledges the first exit: no repeat.
  plant.motor().setFaults(sim::SimMotorFaults{});
  cmd.enable = true;
  for (int i = 0; i < 20; ++i) step();
  ASSERT_EQ(d.state(), ArmState::kEnabled);
  cmd.enable = false;
  seq.clear();
  for (int i = 0; i < 4; ++i) seq += (seq.empty() ? "" : " ") + step();
  EXPECT_EQ(seq, "zero FD - -");
  EXPECT_EQ(d.exitFrames(), 1);
  EXPECT_TRUE(d.exitAcknowledged());
}

TEST(ArmShutdown, ExitAttemptsAreConfigured) {
  const std::string base = "comm_timeout_ticks: 5\nreply_length: 8\nzero_silent_ticks: 10\nhold:\n  kp_nm_per_rad: 1\n  "
                           "kd_nms_per_rad: 1\nfault:\n  damping_kd_nms_per_rad: 1\n";
  EXPECT_EQ(loadArmDriverConfigFromString(base + "exit_attempts: 5\n", "d.yaml").exit_attempts, 5);
  try {
    loadArmDriverConfigFromString(base + "exit_attempts: 0\n", "d.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "d.yaml:9: key 'exit_attempts': value 0 out of range [1, 20]");
  }
}

// A mission run ends with the motor disabled: the last frames the controller
// put on the arm bus (can.log) are the disable sequence, acknowledged.
TEST(ArmShutdown, MissionEndDisablesTheArmMotor) {
  const std::string dir = test::freshTempDir("locoman_arm_shutdown", "mission").string();
  std::string text = test::readFile("config/missions/default.yaml");
  text = text.substr(0, text.find("\nphases:\n")) + "\nphases:\n  - type: wait\n    duration_s: 0.3\n    timeout_s: 2\n";
  const std::string mission = dir + "/m.yaml";
  std::ofstream(mission) << text;
  const test::CommandResult r = test::runLocoman("run " + mission + " --out " + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string summary = test::readFile(dir + "/out/summary.json");
  EXPECT_NE(summary.find("\"arm_exit_acknowledged\": true"), std::string::npos) << summary;
  // can.log (candump): the controller's frames go to id 001.
  const std::vector<std::string> to_motor = test::framesToMotor(test::readFile(dir + "/out/can.log"));
  ASSERT_GE(to_motor.size(), 2u);
  EXPECT_EQ(to_motor.back(), test::kExitMotorModeHex);
  EXPECT_EQ(to_motor[to_motor.size() - 2], test::zeroCommandHex());
}

}  // namespace
}  // namespace locoman
