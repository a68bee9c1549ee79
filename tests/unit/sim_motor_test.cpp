// The simulated MIT motor: torque law and saturation, motor mode, watchdog,
// zeroing, replies to every frame, thermal model and injected faults.

#include <gtest/gtest.h>

#include <cmath>

#include "locoman/arm/mit_protocol.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/core/error.hpp"
#include "sim/arm_rig.hpp"
#include "sim/can_arm_plant.hpp"
#include "sim/sim_motor.hpp"

namespace locoman::sim {
namespace {

MotorModel ak10() { return loadMotorModel("config/arm/motors/ak10-9.yaml"); }

CanFrame cmdFrame(const MotorModel& m, double p, double v, double kp, double kd, double t) {
  return mit::packCommand(m.actuator, mit::MotorCommand{p, v, kp, kd, t}).frame;
}

CanFrame special(const MotorModel& m, mit::SpecialFrame k) { return mit::specialFrame(m.actuator, k); }

mit::MotorReply decode(const MotorModel& m, const CanFrame& f) {
  mit::MotorReply r;
  EXPECT_EQ(mit::decodeReply(m.actuator, f, m.firmware.reply_format, r), mit::DecodeStatus::kOk);
  return r;
}

/// Torque without the gearbox friction (joint at rest).
double torqueAtRest(SimMotor& s, std::uint64_t now_us, double q) { return s.update(now_us, q, 0.0, 0.001); }

TEST(SimMotor, RepliesToEveryFrameIncludingSpecialOnes) {
  const MotorModel m = ak10();
  SimMotor s(m);
  s.sense(0.25, -1.0);
  CanFrame reply;
  for (auto k : {mit::SpecialFrame::kEnterMotorMode, mit::SpecialFrame::kExitMotorMode}) {
    ASSERT_TRUE(s.onFrame(0, special(m, k), reply));
    const auto r = decode(m, reply);
    EXPECT_EQ(r.motor_id, 1);
    EXPECT_NEAR(r.p_rad, 0.25, 25.0 / 65535.0);
    EXPECT_NEAR(r.v_radps, -1.0, 100.0 / 4095.0);
    EXPECT_DOUBLE_EQ(r.temperature_c, 25.0);
    EXPECT_EQ(r.error_code, 0);
  }
  ASSERT_TRUE(s.onFrame(0, cmdFrame(m, 0, 0, 0, 0, 0), reply));
  EXPECT_EQ(s.repliesSent(), 3u);
  // Frames for another motor are not answered.
  CanFrame other = cmdFrame(m, 0, 0, 0, 0, 0);
  other.id = 2;
  EXPECT_FALSE(s.onFrame(0, other, reply));
}

TEST(SimMotor, CommandsAreIgnoredOutsideMotorMode) {
  const MotorModel m = ak10();
  SimMotor s(m);
  CanFrame reply;
  ASSERT_TRUE(s.onFrame(0, cmdFrame(m, 0, 0, 0, 0, 10.0), reply));  // replies, but does not act
  EXPECT_EQ(s.commandsIgnored(), 1u);
  EXPECT_DOUBLE_EQ(torqueAtRest(s, 1000, 0.0), 0.0);
  ASSERT_TRUE(s.onFrame(2000, special(m, mit::SpecialFrame::kEnterMotorMode), reply));
  ASSERT_TRUE(s.onFrame(2000, cmdFrame(m, 0, 0, 0, 0, 10.0), reply));
  EXPECT_NEAR(torqueAtRest(s, 3000, 0.0), 10.0, 130.0 / 4095.0);
  ASSERT_TRUE(s.onFrame(3000, special(m, mit::SpecialFrame::kExitMotorMode), reply));
  EXPECT_DOUBLE_EQ(torqueAtRest(s, 4000, 0.0), 0.0);
}

TEST(SimMotor, TorqueLawAndSaturation) {
  const MotorModel m = ak10();
  SimMotor s(m);
  CanFrame reply;
  s.onFrame(0, special(m, mit::SpecialFrame::kEnterMotorMode), reply);
  s.onFrame(0, cmdFrame(m, 1.0, 0.5, 20.0, 2.0, 1.5), reply);
  const mit::MotorCommand c = s.command();  // as quantised on the wire
  const double q = 0.4, qd = -0.3;
  const double want = c.kp_nm_per_rad * (c.p_des_rad - q) + c.kd_nms_per_rad * (c.v_des_radps - qd) + c.t_ff_nm -
                      m.physics.viscous_friction_nms * qd;
  EXPECT_NEAR(s.update(1000, q, qd, 0.001), want, 1e-12);
  s.onFrame(1000, cmdFrame(m, 10.0, 0, 500.0, 0, 0), reply);
  EXPECT_DOUBLE_EQ(torqueAtRest(s, 2000, 0.0), m.physics.peak_torque_nm);
  s.onFrame(2000, cmdFrame(m, -10.0, 0, 500.0, 0, 0), reply);
  EXPECT_DOUBLE_EQ(torqueAtRest(s, 3000, 0.0), -m.physics.peak_torque_nm);
}

TEST(SimMotor, WatchdogGoesLimpAfter25msWithoutCommands) {
  const MotorModel m = ak10();
  SimMotor s(m);
  CanFrame reply;
  s.onFrame(0, special(m, mit::SpecialFrame::kEnterMotorMode), reply);
  s.onFrame(1000, cmdFrame(m, 0, 0, 0, 0, 5.0), reply);
  for (std::uint64_t t = 2000; t <= 26000; t += 1000) EXPECT_GT(torqueAtRest(s, t, 0.0), 4.9) << t;
  EXPECT_FALSE(s.limp());
  EXPECT_DOUBLE_EQ(torqueAtRest(s, 27000, 0.0), 0.0);  // 26 ms after the last command
  EXPECT_TRUE(s.limp());
  EXPECT_TRUE(s.motorMode());  // limp, not out of motor mode
  EXPECT_EQ(s.watchdogTrips(), 1u);
  EXPECT_DOUBLE_EQ(s.command().t_ff_nm, 0.0);  // the command was zeroed
  s.onFrame(28000, cmdFrame(m, 0, 0, 0, 0, 5.0), reply);  // a fresh command revives it
  EXPECT_GT(torqueAtRest(s, 29000, 0.0), 4.9);
}

TEST(SimMotor, ZeroingSetsTheOffsetAndIsSilent) {
  const MotorModel m = ak10();
  SimMotor s(m);
  s.sense(0.8, 0.0);
  CanFrame reply;
  EXPECT_FALSE(s.onFrame(0, special(m, mit::SpecialFrame::kSetZero), reply));  // silent from FE on
  EXPECT_DOUBLE_EQ(s.zeroOffset(), 0.8);
  EXPECT_DOUBLE_EQ(s.position(), 0.0);
  const std::uint64_t silent_us = m.firmware.zero_silent_ms * 1000ull;
  EXPECT_FALSE(s.onFrame(silent_us - 1, cmdFrame(m, 0, 0, 0, 0, 0), reply));
  ASSERT_TRUE(s.onFrame(silent_us, cmdFrame(m, 0, 0, 0, 0, 0), reply));
  s.sense(1.0, 0.0);
  ASSERT_TRUE(s.onFrame(silent_us, cmdFrame(m, 0, 0, 0, 0, 0), reply));
  EXPECT_NEAR(decode(m, reply).p_rad, 0.2, 25.0 / 65535.0);
}

TEST(SimMotor, ZeroIsIgnoredInMotorModeOnThisFirmware) {
  const MotorModel m = ak10();
  ASSERT_TRUE(m.firmware.zero_only_outside_motor_mode);
  SimMotor s(m);
  s.sense(0.8, 0.0);
  CanFrame reply;
  s.onFrame(0, special(m, mit::SpecialFrame::kEnterMotorMode), reply);
  EXPECT_TRUE(s.onFrame(0, special(m, mit::SpecialFrame::kSetZero), reply));
  EXPECT_DOUBLE_EQ(s.zeroOffset(), 0.0);
  EXPECT_EQ(s.zeroings(), 0u);
}

TEST(SimMotor, ThermalModelHeatsAndReportsOverTemperature) {
  MotorModel m = ak10();
  m.physics.heating_c_per_nm2s = 0.01;  // fast, for the test
  SimMotor s(m);
  CanFrame reply;
  s.onFrame(0, special(m, mit::SpecialFrame::kEnterMotorMode), reply);
  std::uint64_t t = 0;
  while (s.errorCode() == 0 && t < 60'000'000) {
    t += 1000;
    s.onFrame(t, cmdFrame(m, 0, 0, 0, 0, 40.0), reply);
    s.update(t, 0.0, 0.0, 0.001);
  }
  EXPECT_GT(s.temperature(), m.physics.over_temperature_c);
  EXPECT_EQ(s.errorCode(), static_cast<std::uint8_t>(mit::MotorError::kOverTemperature));
  s.onFrame(t, cmdFrame(m, 0, 0, 0, 0, 40.0), reply);
  EXPECT_EQ(decode(m, reply).error_code, 1);
  EXPECT_DOUBLE_EQ(torqueAtRest(s, t + 1000, 0.0), 0.0);  // the firmware protects itself
}

TEST(SimMotor, InjectedFaults) {
  const MotorModel m = ak10();
  SimMotor s(m);
  CanFrame reply;
  SimMotorFaults f;
  f.forced_error = 3;
  s.setFaults(f);
  ASSERT_TRUE(s.onFrame(0, special(m, mit::SpecialFrame::kEnterMotorMode), reply));
  EXPECT_EQ(decode(m, reply).error_code, 3);
  f = SimMotorFaults{};
  f.silent = true;
  s.setFaults(f);
  EXPECT_FALSE(s.onFrame(0, cmdFrame(m, 0, 0, 0, 0, 2.0), reply));
  EXPECT_NEAR(torqueAtRest(s, 1000, 0.0), 2.0, 0.05);  // silent but acting
  f = SimMotorFaults{};
  f.deaf = true;
  s.setFaults(f);
  EXPECT_FALSE(s.onFrame(2000, cmdFrame(m, 0, 0, 0, 0, 0.0), reply));
  EXPECT_NEAR(torqueAtRest(s, 3000, 0.0), 2.0, 0.05);  // the old command stays
}

TEST(SimMotor, ReplyFormatFollowsTheFirmware) {
  MotorModel m = ak10();
  m.firmware.reply_format = mit::ReplyFormat::kVoltage7;
  SimMotor s(m);
  CanFrame reply;
  ASSERT_TRUE(s.onFrame(0, special(m, mit::SpecialFrame::kExitMotorMode), reply));
  EXPECT_EQ(reply.dlc, 7);
  EXPECT_NEAR(decode(m, reply).bus_voltage_v, 24.0, 0.2);
}

TEST(CanArmPlant, RoundTripIsOneTickAndTorqueDrivesTheJoint) {
  const MotorModel m = ak10();
  CanArmPlant plant(m, m.actuator, 0.001);
  CanFrameList tx, rx;
  tx.push_back(special(m, mit::SpecialFrame::kEnterMotorMode));
  plant.onControllerFrames(0, tx);
  EXPECT_DOUBLE_EQ(plant.jointTorque(0, 0.1, 0.0), 0.0);
  EXPECT_TRUE(plant.motor().motorMode());
  plant.collectReplies(1, rx);
  ASSERT_EQ(rx.size(), 1u);
  EXPECT_NEAR(decode(m, rx[0]).p_rad, 0.1, 25.0 / 65535.0);
  tx.clear();
  tx.push_back(cmdFrame(m, 0, 0, 0, 0, 3.0));
  plant.onControllerFrames(1, tx);
  EXPECT_NEAR(plant.jointTorque(1, 0.1, 0.0), 3.0, 0.05);
}


TEST(ArmRig, GravityLowersTheLinkWithTheExpectedAcceleration) {
  ArmRigConfig c;
  c.initial_q_rad = 0.0;  // horizontal, forward
  c.joint_damping_nms = 0.0;
  c.payload_kg = 1.0;
  ArmRig rig(c);
  const double alpha = rig.gravityTorque(0.0) / rig.hingeInertia();
  EXPECT_GT(rig.gravityTorque(0.0), 0.0);  // gravity increases q (lowers the tip)
  for (int i = 0; i < 10; ++i) rig.step(0.0, 0.001);
  EXPECT_NEAR(rig.qd(), alpha * 0.01, 0.02 * alpha * 0.01);
  EXPECT_GT(rig.q(), 0.0);
  // (1.2 * 0.175 + 1.0 * 0.35) / 2.2 from the hinge; I = 1.2 L^2 / 3 + 1.0 L^2.
  EXPECT_NEAR(rig.hingeInertia(), 1.2 * 0.35 * 0.35 / 3.0 + 0.35 * 0.35, 1e-12);
}

TEST(ArmRig, HoldingTorqueHoldsAndHangingIsAtRest) {
  ArmRigConfig c;
  c.initial_q_rad = 0.3;
  ArmRig rig(c);
  for (int i = 0; i < 1000; ++i) rig.step(-rig.gravityTorque(rig.q()), 0.001);
  EXPECT_NEAR(rig.q(), 0.3, 1e-3);
  ArmRig hanging(ArmRigConfig{});
  for (int i = 0; i < 1000; ++i) hanging.step(0.0, 0.001);
  EXPECT_NEAR(hanging.q(), M_PI / 2, 1e-6);
  EXPECT_THROW(ArmRig(ArmRigConfig{0.35, -1.0}), Error);
}

}  // namespace
}  // namespace locoman::sim
