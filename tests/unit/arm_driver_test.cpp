// The arm driver's state machine and every fault, against the simulated motor
// on the virtual bus (CanArmPlant) or against scripted frames.

#include <gtest/gtest.h>

#include "support/alloc_counter.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <vector>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/arm/arm_trajectory.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/core/error.hpp"
#include "locoman/runtime/cycle_records.hpp"
#include "sim/can_arm_plant.hpp"

namespace locoman {
namespace {

static_assert(std::is_same_v<ArmFrameList, CanFrameList>, "the driver's frame list must be the cycle records' list");

ActuatorConfig actuator() {
  ActuatorConfig a;
  a.model = "AK10-9";
  a.can_id = 1;
  a.master_id = 0;
  a.torque_limit_nm = 48.0;
  return a;
}

ArmDriverConfig driverConfig() {
  ArmDriverConfig c = loadArmDriverConfig("config/arm/driver.yaml");
  c.zero_silent_ticks = 20;  // keeps the zeroing tests short
  return c;
}

/// Driver + CanArmPlant + a 1-DoF joint (inertia, no gravity), stepped like the simulator.
struct Rig {
  Rig() : Rig(loadMotorModel("config/arm/motors/ak10-9.yaml")) {}
  explicit Rig(const MotorModel& m)
      : model(withShortZeroSilence(m)), plant(model, actuator(), 0.001), driver(actuator(), driverConfig()) {}
  static MotorModel withShortZeroSilence(MotorModel m) {
    m.firmware.zero_silent_ms = driverConfig().zero_silent_ticks;  // motor and driver agree on the wait
    return m;
  }

  /// One tick; returns the event bits.
  std::uint32_t step() {
    rx.clear();
    tx.clear();
    plant.collectReplies(tick, rx);
    const std::uint32_t ev = driver.step(tick, rx, cmd, tx, diag);
    events |= ev;
    plant.onControllerFrames(tick, tx);
    const double tau = plant.jointTorque(tick, q, qd);
    qd += tau / inertia * 0.001;
    q += qd * 0.001;
    ++tick;
    return ev;
  }
  void run(int n) {
    for (int i = 0; i < n; ++i) step();
  }
  /// Steps until the driver reaches `s` (at most `limit` ticks); returns the ticks taken or -1.
  int runUntil(ArmState s, int limit) {
    for (int i = 0; i < limit; ++i) {
      if (driver.state() == s) return i;
      step();
    }
    return driver.state() == s ? limit : -1;
  }

  MotorModel model;
  sim::CanArmPlant plant;
  ArmDriver driver;
  ArmCommand cmd;
  CanFrameList rx, tx;
  ArmDiagnostics diag;
  std::uint64_t tick = 0;
  std::uint32_t events = 0;
  double q = 0.0, qd = 0.0, inertia = 0.05;
};

bool isSpecial(const CanFrame& f, mit::SpecialFrame k) {
  mit::SpecialFrame got;
  return mit::isSpecialFrame(f, got) && got == k;
}

bool isZeroCommand(const CanFrame& f) {
  return f == mit::packCommand(actuator(), mit::MotorCommand{}).frame;
}

TEST(ArmDriverConfig, LoadsStrictly) {
  const ArmDriverConfig c = loadArmDriverConfig("config/arm/driver.yaml");
  EXPECT_EQ(c.comm_timeout_ticks, 5);
  EXPECT_EQ(c.reply_format, mit::ReplyFormat::kFull8);
  const std::string text =
      "comm_timeout_ticks: 5\nreply_length: 8\nzero_silent_ticks: 10\nhold:\n  kp_nm_per_rad: 1\n  "
      "kd_nms_per_rad: 1\nfault:\n  damping_kd_nms_per_rad: 1\n";
  EXPECT_NO_THROW(loadArmDriverConfigFromString(text, "d.yaml"));
  try {
    loadArmDriverConfigFromString(text + "comm_timeout_tick: 3\n", "d.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("comm_timeout_tick"), std::string::npos) << e.what();
  }
  ArmDriverConfig bad = c;
  bad.hold_kd_nms_per_rad = 9.0;  // above the AK kd range
  EXPECT_THROW(ArmDriver(actuator(), bad), Error);
}

TEST(ArmDriver, StaysSilentWhileDisabled) {
  Rig r;
  r.run(50);
  EXPECT_EQ(r.driver.state(), ArmState::kDisabled);
  EXPECT_EQ(r.diag.frames_sent, 0u);
  EXPECT_EQ(r.diag.replies_missed, 0u);
}

TEST(ArmDriver, EnableSendsZeroCommandThenEnterThenCommandsEveryTick) {
  Rig r;
  r.cmd.enable = true;
  r.step();
  ASSERT_EQ(r.tx.size(), 1u);
  EXPECT_TRUE(isZeroCommand(r.tx[0]));
  EXPECT_EQ(r.driver.state(), ArmState::kEnabling);
  r.step();
  ASSERT_EQ(r.tx.size(), 1u);
  EXPECT_TRUE(isSpecial(r.tx[0], mit::SpecialFrame::kEnterMotorMode));
  EXPECT_TRUE(r.plant.motor().motorMode());
  const std::uint32_t ev = r.step();  // the reply to FC arrives: enabled, and this tick already commands
  EXPECT_EQ(r.driver.state(), ArmState::kEnabled);
  EXPECT_TRUE(ev & kEventArmEnabled);
  EXPECT_EQ(r.tx.size(), 1u);
  for (int i = 0; i < 1000; ++i) {
    r.step();
    ASSERT_EQ(r.tx.size(), 1u) << "tick " << r.tick;
  }
  EXPECT_EQ(r.diag.frames_sent, 1003u);
  EXPECT_EQ(r.diag.replies_ok, 1002u);  // the last frame's reply is still on the bus
  EXPECT_EQ(r.diag.replies_missed, 0u);
  EXPECT_EQ(r.diag.fault_flags, 0u);
  EXPECT_EQ(r.events & kEventArmFault, 0u);
}

TEST(ArmDriver, TracksAPositionCommandThroughTheMotor) {
  Rig r;
  r.cmd.enable = true;
  r.cmd.q_des_rad = 0.5;
  r.cmd.kp_nm_per_rad = 50.0;
  r.cmd.kd_nms_per_rad = 2.0;
  r.run(1500);
  EXPECT_NEAR(r.q, 0.5, 2e-3);
  EXPECT_NEAR(r.driver.joint().q_rad, 0.5, 2e-3);
  EXPECT_TRUE(r.driver.joint().valid);
  EXPECT_NEAR(r.diag.q_rad, r.driver.joint().q_rad, 0.0);
  EXPECT_NEAR(r.diag.temperature_c, 25.0, 1.0);
}

TEST(ArmDriver, HoldKeepsThePositionWhereHoldBegan) {
  Rig r;
  r.cmd.enable = true;
  r.cmd.q_des_rad = 0.3;
  r.cmd.kp_nm_per_rad = 50.0;
  r.cmd.kd_nms_per_rad = 2.0;
  r.run(1000);
  r.cmd.hold = true;
  r.cmd.q_des_rad = -1.0;  // ignored while holding
  r.run(1000);
  EXPECT_NEAR(r.q, 0.3, 5e-3);
  mit::MotorCommand c;
  ASSERT_TRUE(mit::unpackCommand(actuator(), r.tx[0], c));
  EXPECT_NEAR(c.kp_nm_per_rad, r.driver.config().hold_kp_nm_per_rad, 500.0 / 4095.0);
}

TEST(ArmDriver, DisableSendsZeroCommandThenExit) {
  Rig r;
  r.cmd.enable = true;
  r.run(100);
  r.cmd.enable = false;
  r.step();
  ASSERT_EQ(r.tx.size(), 1u);
  EXPECT_TRUE(isZeroCommand(r.tx[0]));
  EXPECT_EQ(r.driver.state(), ArmState::kDisabling);
  const std::uint32_t ev = r.step();
  ASSERT_EQ(r.tx.size(), 1u);
  EXPECT_TRUE(isSpecial(r.tx[0], mit::SpecialFrame::kExitMotorMode));
  EXPECT_TRUE(ev & kEventArmDisabled);
  r.step();
  EXPECT_EQ(r.driver.state(), ArmState::kDisabled);
  EXPECT_FALSE(r.plant.motor().motorMode());
  const auto sent = r.diag.frames_sent;
  r.run(100);
  EXPECT_EQ(r.diag.frames_sent, sent);
  EXPECT_EQ(r.diag.replies_missed, 0u);
}

TEST(ArmDriver, ZeroingExitsZeroesWaitsAndReenters) {
  Rig r;
  r.q = 0.7;  // the joint rests away from the motor's zero
  r.cmd.enable = true;
  r.cmd.hold = true;
  r.run(50);
  EXPECT_NEAR(r.driver.joint().q_rad, 0.7, 1e-3);
  r.cmd.zero = true;
  r.step();
  EXPECT_EQ(r.driver.state(), ArmState::kZeroing);
  EXPECT_TRUE(isZeroCommand(r.tx[0]));
  r.step();
  EXPECT_TRUE(isSpecial(r.tx[0], mit::SpecialFrame::kExitMotorMode));
  r.step();
  EXPECT_TRUE(isSpecial(r.tx[0], mit::SpecialFrame::kSetZero));
  EXPECT_NEAR(r.plant.motor().zeroOffset(), r.q, 1e-3);
  const auto sent = r.diag.frames_sent;
  for (int i = 0; i < driverConfig().zero_silent_ticks; ++i) {
    r.step();
    EXPECT_TRUE(r.tx.empty()) << "frame sent during the silent period";
  }
  EXPECT_EQ(r.diag.frames_sent, sent);
  ASSERT_GE(r.runUntil(ArmState::kEnabled, 10), 0);
  EXPECT_EQ(r.diag.zeroings, 1u);
  EXPECT_EQ(r.plant.motor().zeroings(), 1u);
  r.run(20);
  EXPECT_NEAR(r.driver.joint().q_rad, 0.0, 0.01);  // the same pose now reads as zero
  EXPECT_EQ(r.diag.replies_missed, 0u);
  EXPECT_EQ(r.diag.fault_flags, 0u);
  // zero acts on the rising edge only: keeping it true does not zero again.
  r.run(100);
  EXPECT_EQ(r.diag.zeroings, 1u);
}

TEST(ArmDriver, ZeroingFromDisabledEndsDisabled) {
  Rig r;
  r.cmd.zero = true;
  r.run(3 + driverConfig().zero_silent_ticks + 5);
  EXPECT_EQ(r.driver.state(), ArmState::kDisabled);
  EXPECT_EQ(r.diag.zeroings, 1u);
  EXPECT_FALSE(r.plant.motor().motorMode());
}

TEST(ArmDriver, NoReplyForTimeoutTicksIsCommunicationLost) {
  Rig r;
  r.cmd.enable = true;
  r.run(100);
  // The motor's replies never reach the controller from tick 100 on.
  CanEndpointFaults f;
  f.rx.silent_from_tick = sim::CanArmPlant::busTick(100);
  f.rx.silent_until_tick = sim::CanArmPlant::busTick(200);
  r.plant.bus().setFaults(sim::CanArmPlant::kControllerEndpoint, f);
  int ticks = 0;
  while (!(r.step() & kEventArmFault)) ASSERT_LT(++ticks, 50);
  EXPECT_EQ(r.diag.replies_missed, 5u);  // exactly comm_timeout_ticks missed replies
  EXPECT_EQ(r.driver.state(), ArmState::kFault);
  EXPECT_EQ(r.diag.fault_flags, kArmFaultCommLost);
  EXPECT_EQ(r.diag.comm_lost_events, 1u);
  // Reaction: a damping command every tick (kp = 0).
  r.step();
  ASSERT_EQ(r.tx.size(), 1u);
  mit::MotorCommand c;
  ASSERT_TRUE(mit::unpackCommand(actuator(), r.tx[0], c));
  EXPECT_DOUBLE_EQ(c.kp_nm_per_rad, 0.0);
  EXPECT_NEAR(c.kd_nms_per_rad, r.driver.config().fault_damping_kd_nms_per_rad, 5.0 / 4095.0);
  // The event is raised once, the count does not grow while the fault stays latched.
  r.run(50);
  EXPECT_EQ(r.diag.comm_lost_events, 1u);
  // Enable is refused while latched; clearing after the link is back resumes.
  r.run(60);
  r.cmd.clear_faults = true;
  r.step();
  EXPECT_EQ(r.driver.state(), ArmState::kEnabled);
  r.run(50);
  EXPECT_EQ(r.diag.fault_flags, 0u);
  EXPECT_EQ(r.driver.state(), ArmState::kEnabled);
}

TEST(ArmDriver, CommLostWhileEnablingIsDetectedToo) {
  Rig r;
  sim::SimMotorFaults mf;
  mf.deaf = true;  // the motor is unplugged
  r.plant.motor().setFaults(mf);
  r.cmd.enable = true;
  r.run(20);
  EXPECT_EQ(r.diag.fault_flags, kArmFaultCommLost);
  EXPECT_TRUE(r.events & kEventArmFault);
  EXPECT_EQ(r.driver.state(), ArmState::kFault);
  // Disabling from fault still sends zero command + exit (again while the deaf motor does not
  // answer: exit_attempts sequences of two ticks), then stays disabled (fault latched).
  r.cmd.enable = false;
  r.run(2 * r.driver.config().exit_attempts + 3);
  EXPECT_EQ(r.driver.state(), ArmState::kDisabled);
  r.cmd.enable = true;
  r.run(10);
  EXPECT_EQ(r.driver.state(), ArmState::kDisabled) << "enabled with a latched fault";
}

TEST(ArmDriver, MotorErrorByteLatchesUntilCleared) {
  Rig r;
  r.cmd.enable = true;
  r.run(100);
  sim::SimMotorFaults mf;
  mf.force_temperature = true;
  mf.forced_temperature_c = 120.0;  // over-temperature -> error code 1
  r.plant.motor().setFaults(mf);
  int ticks = 0;
  while (!(r.step() & kEventArmFault)) ASSERT_LT(++ticks, 5);
  EXPECT_EQ(r.diag.fault_flags, kArmFaultMotorError);
  EXPECT_EQ(r.diag.motor_error_events, 1u);
  EXPECT_EQ(r.diag.last_error_code, 1u);
  EXPECT_EQ(r.driver.state(), ArmState::kFault);
  // Clearing while the motor still reports the error latches it again at once.
  r.cmd.clear_faults = true;
  r.step();
  r.cmd.clear_faults = false;
  r.step();
  EXPECT_EQ(r.diag.fault_flags, kArmFaultMotorError);
  EXPECT_EQ(r.diag.motor_error_events, 2u);
  // Latched: the error going away does not clear it by itself.
  r.plant.motor().setFaults(sim::SimMotorFaults{});
  r.run(20);
  EXPECT_EQ(r.diag.fault_flags, kArmFaultMotorError);
  EXPECT_EQ(r.driver.state(), ArmState::kFault);
  r.cmd.clear_faults = true;
  r.run(20);
  EXPECT_EQ(r.diag.fault_flags, 0u);
  EXPECT_EQ(r.driver.state(), ArmState::kEnabled);
}

TEST(ArmDriver, ForcedErrorByteIsAFault) {
  Rig r;
  r.cmd.enable = true;
  r.run(20);
  sim::SimMotorFaults mf;
  mf.forced_error = static_cast<std::uint8_t>(mit::MotorError::kEncoder);
  r.plant.motor().setFaults(mf);
  r.run(3);
  EXPECT_EQ(r.diag.fault_flags, kArmFaultMotorError);
  EXPECT_EQ(r.diag.last_error_code, 5u);
}

TEST(ArmDriver, WrongMotorIdIsCountedAndIgnored) {
  Rig r;
  r.cmd.enable = true;
  r.run(20);
  const double q_before = r.driver.joint().q_rad;
  // Corrupt byte 0 (the motor id) of every reply.
  CanEndpointFaults f;
  f.tx.corrupt_every_n = 1;
  f.tx.corrupt_byte = 0;
  f.tx.corrupt_xor = 0x06;  // id 1 -> 7
  r.plant.bus().setFaults(sim::CanArmPlant::kMotorEndpoint, f);
  r.run(3);
  EXPECT_EQ(r.diag.bad_id, 2u);  // the first of the three replies was already on the wire
  EXPECT_EQ(r.diag.fault_flags, 0u);
  EXPECT_DOUBLE_EQ(r.driver.joint().q_rad, q_before);
  // Only wrong-id replies for comm_timeout_ticks is a communication loss.
  r.run(2);  // 4 ticks in a row without a valid reply
  EXPECT_EQ(r.diag.fault_flags, 0u);
  r.step();  // the 5th
  EXPECT_EQ(r.diag.fault_flags, kArmFaultCommLost);
}

TEST(ArmDriver, BadLengthIsCountedAndIgnored) {
  // The motor answers in the 6-byte format while the driver expects 8.
  MotorModel m = loadMotorModel("config/arm/motors/ak10-9.yaml");
  m.firmware.reply_format = mit::ReplyFormat::kShort6;
  Rig r(m);
  r.cmd.enable = true;
  r.run(4);
  EXPECT_EQ(r.diag.bad_length, 3u);  // replies to the zero command, FC and the first keep-alive
  EXPECT_EQ(r.diag.replies_ok, 0u);
  EXPECT_EQ(r.driver.state(), ArmState::kEnabling);
  r.run(10);
  EXPECT_EQ(r.diag.fault_flags, kArmFaultCommLost);
}

TEST(ArmDriver, OccasionalDropsAreCountedButAreNoFault) {
  Rig r;
  r.cmd.enable = true;
  r.run(20);
  CanEndpointFaults f;
  f.tx.drop_every_n = 3;  // every third reply of the motor is lost
  r.plant.bus().setFaults(sim::CanArmPlant::kMotorEndpoint, f);
  r.run(300);
  // One missed tick per dropped reply (the bus's own count; the last drop may still be unaccounted).
  const auto dropped = r.plant.bus().faultCounters(sim::CanArmPlant::kMotorEndpoint).dropped;
  EXPECT_GE(dropped, 99u);
  EXPECT_LE(r.diag.replies_missed, dropped);
  EXPECT_GE(r.diag.replies_missed + 1, dropped);
  EXPECT_EQ(r.diag.fault_flags, 0u);
  EXPECT_EQ(r.driver.state(), ArmState::kEnabled);
}

TEST(ArmDriver, RepliesDelayedByATickAreLateNotLost) {
  Rig r;
  r.cmd.enable = true;
  r.run(20);
  CanEndpointFaults f;
  f.tx.delay_ticks = sim::CanArmPlant::kBusTicksPerTick;  // one simulator tick late
  r.plant.bus().setFaults(sim::CanArmPlant::kMotorEndpoint, f);
  const auto ok_before = r.diag.replies_ok;
  r.run(200);
  EXPECT_LE(r.diag.replies_missed, 1u);  // only the tick where the delay began
  EXPECT_GE(r.diag.replies_ok - ok_before, 199u);
  EXPECT_EQ(r.diag.fault_flags, 0u);
}

TEST(ArmDriver, DuplicatedRepliesAreHarmless) {
  Rig r;
  r.cmd.enable = true;
  r.run(20);
  CanEndpointFaults f;
  f.tx.duplicate_every_n = 1;
  r.plant.bus().setFaults(sim::CanArmPlant::kMotorEndpoint, f);
  const auto ok_before = r.diag.replies_ok;
  r.run(100);
  EXPECT_EQ(r.diag.replies_ok - ok_before, 199u);  // the first reply was on the wire before the fault
  EXPECT_EQ(r.diag.replies_missed, 0u);
  EXPECT_EQ(r.diag.fault_flags, 0u);
}

TEST(ArmDriver, BusOffIsAFault) {
  Rig r;
  r.cmd.enable = true;
  r.run(50);
  CanEndpointFaults f;
  f.bus_off_from_tick = sim::CanArmPlant::busTick(60);
  f.bus_off_until_tick = sim::CanArmPlant::busTick(80);
  r.plant.bus().setFaults(sim::CanArmPlant::kControllerEndpoint, f);
  r.run(10);  // ticks 50..59
  EXPECT_EQ(r.diag.fault_flags, 0u);
  EXPECT_TRUE(r.step() & kEventArmFault);  // tick 60: the error frame arrives
  EXPECT_TRUE(r.diag.fault_flags & kArmFaultBusOff);
  EXPECT_EQ(r.diag.bus_off_events, 1u);
  EXPECT_EQ(r.driver.state(), ArmState::kFault);
  r.run(40);  // the bus restarts at tick 80
  r.cmd.clear_faults = true;
  r.run(10);
  EXPECT_EQ(r.diag.fault_flags, 0u);
  EXPECT_EQ(r.driver.state(), ArmState::kEnabled);
  EXPECT_EQ(r.diag.bus_off_events, 1u);
}

TEST(ArmDriver, ScriptedFramesForeignIdsAndErrorFrames) {
  ArmDriver d(actuator(), driverConfig());
  ArmCommand cmd;
  CanFrameList rx, tx;
  ArmDiagnostics diag;
  CanFrame other;
  other.id = 0x123;
  other.dlc = 2;
  rx.push_back(other);
  CanFrame warn;  // an error frame without the bus-off class: not a fault
  warn.error = true;
  warn.id = 0x04;
  rx.push_back(warn);
  EXPECT_EQ(d.step(0, rx, cmd, tx, diag), 0u);
  EXPECT_EQ(diag.foreign_frames, 1u);
  EXPECT_EQ(diag.fault_flags, 0u);
  rx.clear();
  CanFrame off;
  off.error = true;
  off.id = 0x40;
  rx.push_back(off);
  EXPECT_TRUE(d.step(1, rx, cmd, tx, diag) & kEventArmFault);
  EXPECT_EQ(diag.fault_flags, kArmFaultBusOff);
  EXPECT_EQ(d.state(), ArmState::kDisabled);  // nothing to damp while disabled
}

TEST(ArmDriver, ClampedCommandsAreCounted) {
  Rig r;
  r.cmd.enable = true;
  r.cmd.kp_nm_per_rad = 1e4;
  r.run(10);
  EXPECT_GT(r.diag.clamped_commands, 0u);
}

TEST(ArmDriver, FullTxListIsCountedNotOverrun) {
  ArmDriver d(actuator(), driverConfig());
  ArmCommand cmd;
  cmd.enable = true;
  CanFrameList rx, tx;
  for (std::size_t i = 0; i < tx.capacity(); ++i) tx.push_back(CanFrame{});
  ArmDiagnostics diag;
  d.step(0, rx, cmd, tx, diag);
  EXPECT_EQ(diag.tx_overflow, 1u);
  EXPECT_EQ(diag.frames_sent, 0u);
}

TEST(ArmDriver, StepAllocatesNothing) {
  Rig r;
  r.cmd.enable = true;
  r.run(5);
  ArmDriver d(actuator(), driverConfig());
  ArmCommand cmd;
  cmd.enable = true;
  CanFrameList rx, tx;
  ArmDiagnostics diag;
  const long before = test::allocationCount();
  for (std::uint64_t t = 0; t < 2000; ++t) {
    rx = r.rx;
    tx.clear();
    cmd.zero = (t == 500);
    d.step(t, rx, cmd, tx, diag);
  }
  EXPECT_EQ(test::allocationCount(), before);
}

TEST(ArmDriver, DeterministicRunToRun) {
  auto run = [] {
    Rig r;
    r.cmd.enable = true;
    r.cmd.kp_nm_per_rad = 30.0;
    r.cmd.kd_nms_per_rad = 1.0;
    std::vector<CanFrame> frames;
    for (int i = 0; i < 500; ++i) {
      r.cmd.q_des_rad = 0.5 * std::sin(i * 0.01);
      r.step();
      for (const auto& f : r.tx) frames.push_back(f);
    }
    return frames;
  };
  EXPECT_EQ(run(), run());
}


TEST(ArmTrajectory, DefaultFileLoadsAndIsMinimumJerk) {
  const ArmTrajectory t = loadArmTrajectory("config/arm/trajectory.yaml", -12.5, 12.5);
  ASSERT_GE(t.points.size(), 2u);
  EXPECT_DOUBLE_EQ(t.points.front().time_s, 0.0);
  double q, qd;
  t.evaluate(-1.0, q, qd);
  EXPECT_DOUBLE_EQ(q, t.points.front().q_rad);
  t.evaluate(1e9, q, qd);
  EXPECT_DOUBLE_EQ(q, t.points.back().q_rad);
  EXPECT_DOUBLE_EQ(qd, 0.0);
  // Waypoints are hit with zero speed; midway of a segment the speed is 1.875 dq / T.
  const auto& a = t.points[0];
  const auto& b = t.points[1];
  t.evaluate(b.time_s, q, qd);
  EXPECT_NEAR(q, b.q_rad, 1e-12);
  EXPECT_NEAR(qd, 0.0, 1e-12);
  t.evaluate(0.5 * (a.time_s + b.time_s), q, qd);
  EXPECT_NEAR(q, 0.5 * (a.q_rad + b.q_rad), 1e-12);
  EXPECT_NEAR(qd, 1.875 * (b.q_rad - a.q_rad) / (b.time_s - a.time_s), 1e-12);
  // The rate is the derivative of the angle.
  double q1, q2, unused;
  t.evaluate(0.7, q1, unused);
  t.evaluate(0.7 + 1e-6, q2, unused);
  t.evaluate(0.7 + 0.5e-6, q, qd);
  EXPECT_NEAR(qd, (q2 - q1) / 1e-6, 1e-5);
}

TEST(ArmTrajectory, StrictErrors) {
  const std::string head = "gains:\n  kp_nm_per_rad: 100\n  kd_nms_per_rad: 2\nzero_first: false\nsettle_s: 0\nhold_s: 0\n";
  EXPECT_NO_THROW(loadArmTrajectoryFromString(head + "waypoints:\n  - [0, 0]\n  - [1, 0.5]\n", "t.yaml", -1, 1));
  EXPECT_THROW(loadArmTrajectoryFromString(head + "waypoints:\n  - [0, 0]\n  - [1, 2.0]\n", "t.yaml", -1, 1), Error);
  EXPECT_THROW(loadArmTrajectoryFromString(head + "waypoints:\n  - [0, 0]\n  - [0, 0.5]\n", "t.yaml", -1, 1), Error);
  EXPECT_THROW(loadArmTrajectoryFromString(head + "waypoints:\n  - [0.5, 0]\n  - [1, 0.5]\n", "t.yaml", -1, 1), Error);
  EXPECT_THROW(loadArmTrajectoryFromString(head + "waypoints:\n  - [0, 0]\n", "t.yaml", -1, 1), Error);
  EXPECT_THROW(loadArmTrajectoryFromString(head + "waypoints:\n  - [0, 0, 1]\n  - [1, 0]\n", "t.yaml", -1, 1), Error);
  try {
    loadArmTrajectoryFromString(head + "speed: 3\nwaypoints:\n  - [0, 0]\n  - [1, 0.5]\n", "t.yaml", -1, 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("speed"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace locoman
