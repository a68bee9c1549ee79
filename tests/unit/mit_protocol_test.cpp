// MIT mini-cheetah protocol: packing against hand-computed bytes, clamping,
// round trips, the reply variants, the special frames and the motor model files.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "locoman/arm/mit_protocol.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

using mit::MotorCommand;

/// AK10-9 ranges with the driver limit at the CAN range, so range ends are reachable.
ActuatorConfig ak10() {
  ActuatorConfig a;
  a.model = "AK10-9";
  a.can_id = 1;
  a.master_id = 0;
  a.torque_limit_nm = 65.0;
  return a;
}

std::array<std::uint8_t, 8> bytes(const CanFrame& f) { return f.data; }

TEST(MitFloatUint, ExactFormulaAtEndsAndMid) {
  EXPECT_EQ(mit::floatToUint(-12.5, -12.5, 12.5, 16), 0u);
  EXPECT_EQ(mit::floatToUint(12.5, -12.5, 12.5, 16), 65535u);
  EXPECT_EQ(mit::floatToUint(0.0, -12.5, 12.5, 16), 32767u);  // 32767.5 truncated
  EXPECT_EQ(mit::floatToUint(0.0, -65.0, 65.0, 12), 2047u);
  EXPECT_EQ(mit::floatToUint(100.0, 0.0, 500.0, 12), 819u);
  EXPECT_EQ(mit::floatToUint(25.64, -25.64, 25.64, 12), 4095u);
  EXPECT_DOUBLE_EQ(mit::uintToFloat(0, -12.5, 12.5, 16), -12.5);
  EXPECT_DOUBLE_EQ(mit::uintToFloat(65535, -12.5, 12.5, 16), 12.5);
  EXPECT_DOUBLE_EQ(mit::uintToFloat(4095, 0.0, 5.0, 12), 5.0);
}

TEST(MitFloatUint, ClampsInsteadOfWrapping) {
  EXPECT_EQ(mit::floatToUint(13.0, -12.5, 12.5, 16), 65535u);
  EXPECT_EQ(mit::floatToUint(-1e9, -12.5, 12.5, 16), 0u);
  EXPECT_EQ(mit::floatToUint(std::numeric_limits<double>::quiet_NaN(), -1.0, 1.0, 12), 0u);
}

TEST(MitPack, AllMinimaAreZeroBytes) {
  const auto r = mit::packCommand(ak10(), MotorCommand{-12.5, -50.0, 0.0, 0.0, -65.0});
  EXPECT_EQ(r.frame.id, 1u);
  EXPECT_EQ(r.frame.dlc, 8);
  EXPECT_FALSE(r.frame.extended);
  for (auto b : bytes(r.frame)) EXPECT_EQ(b, 0x00);
  EXPECT_EQ(r.clamped, 0);
}

TEST(MitPack, AllMaximaAreFFBytes) {
  const auto r = mit::packCommand(ak10(), MotorCommand{12.5, 50.0, 500.0, 5.0, 65.0});
  for (auto b : bytes(r.frame)) EXPECT_EQ(b, 0xFF);
  EXPECT_EQ(r.clamped, 0);
}

TEST(MitPack, MidRangeHandComputed) {
  // p 0 -> 0x7FFF, v 0 -> 0x7FF, kp 250 -> 0x7FF, kd 2.5 -> 0x7FF, t 0 -> 0x7FF.
  const auto r = mit::packCommand(ak10(), MotorCommand{0.0, 0.0, 250.0, 2.5, 0.0});
  const std::array<std::uint8_t, 8> want{0x7F, 0xFF, 0x7F, 0xF7, 0xFF, 0x7F, 0xF7, 0xFF};
  EXPECT_EQ(bytes(r.frame), want);
}

TEST(MitPack, AsymmetricHandComputed) {
  // p 6.25 -> 49151 = 0xBFFF; v 25 -> 3071 = 0xBFF; kp 100 -> 819 = 0x333;
  // kd 1 -> 819 = 0x333; t -32.5 -> 1023 = 0x3FF.
  const auto r = mit::packCommand(ak10(), MotorCommand{6.25, 25.0, 100.0, 1.0, -32.5});
  const std::array<std::uint8_t, 8> want{0xBF, 0xFF, 0xBF, 0xF3, 0x33, 0x33, 0x33, 0xFF};
  EXPECT_EQ(bytes(r.frame), want);
}

TEST(MitPack, ClampsEachFieldAndReportsIt) {
  const auto r = mit::packCommand(ak10(), MotorCommand{20.0, -80.0, 900.0, -1.0, 100.0});
  const auto ends = mit::packCommand(ak10(), MotorCommand{12.5, -50.0, 500.0, 0.0, 65.0});
  EXPECT_EQ(bytes(r.frame), bytes(ends.frame));
  EXPECT_EQ(r.clamped, mit::kClampPosition | mit::kClampVelocity | mit::kClampKp | mit::kClampKd | mit::kClampTorque);
}

TEST(MitPack, TorqueLimitOfTheDriverAppliesInsideTheCanRange) {
  ActuatorConfig a = ak10();
  a.torque_limit_nm = 48.0;
  MotorCommand c;
  c.t_ff_nm = 60.0;
  const auto r = mit::packCommand(a, c);
  EXPECT_TRUE(r.clamped & mit::kClampTorque);
  MotorCommand back;
  ASSERT_TRUE(mit::unpackCommand(a, r.frame, back));
  EXPECT_NEAR(back.t_ff_nm, 48.0, 130.0 / 4095.0);
}

TEST(MitPack, NonFiniteFieldsBecomeSafeValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto r = mit::packCommand(ak10(), MotorCommand{0.0, 0.0, nan, 1.0, std::numeric_limits<double>::infinity()});
  EXPECT_TRUE(r.clamped & mit::kClampNotFinite);
  MotorCommand back;
  ASSERT_TRUE(mit::unpackCommand(ak10(), r.frame, back));
  EXPECT_DOUBLE_EQ(back.kp_nm_per_rad, 0.0);
  EXPECT_NEAR(back.t_ff_nm, 0.0, 130.0 / 4095.0);
}

TEST(MitPack, RoundTripWithinOneLsb) {
  const ActuatorConfig a = ak10();
  const double lsb_p = 25.0 / 65535.0, lsb_v = 100.0 / 4095.0, lsb_kp = 500.0 / 4095.0, lsb_kd = 5.0 / 4095.0,
               lsb_t = 130.0 / 4095.0;
  for (int i = 0; i <= 200; ++i) {
    const double s = i / 200.0;
    const MotorCommand c{-12.5 + 25.0 * s, 50.0 - 100.0 * s, 500.0 * s, 5.0 * (1.0 - s), -65.0 + 130.0 * s * s};
    MotorCommand b;
    ASSERT_TRUE(mit::unpackCommand(a, mit::packCommand(a, c).frame, b));
    EXPECT_LE(std::fabs(b.p_des_rad - c.p_des_rad), lsb_p);
    EXPECT_LE(std::fabs(b.v_des_radps - c.v_des_radps), lsb_v);
    EXPECT_LE(std::fabs(b.kp_nm_per_rad - c.kp_nm_per_rad), lsb_kp);
    EXPECT_LE(std::fabs(b.kd_nms_per_rad - c.kd_nms_per_rad), lsb_kd);
    EXPECT_LE(std::fabs(b.t_ff_nm - c.t_ff_nm), lsb_t);
  }
}

TEST(MitPack, UnpackRejectsOtherIdsLengthsAndSpecialFrames) {
  const ActuatorConfig a = ak10();
  CanFrame f = mit::packCommand(a, MotorCommand{}).frame;
  MotorCommand c;
  EXPECT_TRUE(mit::unpackCommand(a, f, c));
  CanFrame g = f;
  g.id = 2;
  EXPECT_FALSE(mit::unpackCommand(a, g, c));
  g = f;
  g.dlc = 7;
  EXPECT_FALSE(mit::unpackCommand(a, g, c));
  EXPECT_FALSE(mit::unpackCommand(a, mit::specialFrame(a, mit::SpecialFrame::kEnterMotorMode), c));
}

TEST(MitSpecial, ExactBytes) {
  const ActuatorConfig a = ak10();
  const std::uint8_t last[3] = {0xFC, 0xFD, 0xFE};
  const mit::SpecialFrame kinds[3] = {mit::SpecialFrame::kEnterMotorMode, mit::SpecialFrame::kExitMotorMode,
                                      mit::SpecialFrame::kSetZero};
  for (int k = 0; k < 3; ++k) {
    const CanFrame f = mit::specialFrame(a, kinds[k]);
    EXPECT_EQ(f.id, 1u);
    EXPECT_EQ(f.dlc, 8);
    const std::array<std::uint8_t, 8> want{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, last[k]};
    EXPECT_EQ(f.data, want);
    mit::SpecialFrame got;
    ASSERT_TRUE(mit::isSpecialFrame(f, got));
    EXPECT_EQ(got, kinds[k]);
  }
  CanFrame f = mit::specialFrame(a, mit::SpecialFrame::kSetZero);
  f.data[7] = 0xFB;
  mit::SpecialFrame got;
  EXPECT_FALSE(mit::isSpecialFrame(f, got));
  // An all-maximum command is FF..FF, not a special frame.
  EXPECT_FALSE(mit::isSpecialFrame(mit::packCommand(a, MotorCommand{12.5, 50, 500, 5, 65}).frame, got));
}

TEST(MitReply, DecodesHandMade8ByteReply) {
  CanFrame f;
  f.id = 0;
  f.dlc = 8;
  f.data = {0x01, 0x80, 0x00, 0x80, 0x08, 0x00, 0x2D, 0x02};
  mit::MotorReply r;
  ASSERT_EQ(mit::decodeReply(ak10(), f, mit::ReplyFormat::kFull8, r), mit::DecodeStatus::kOk);
  EXPECT_EQ(r.motor_id, 1);
  EXPECT_NEAR(r.p_rad, 32768.0 * 25.0 / 65535.0 - 12.5, 1e-12);
  EXPECT_NEAR(r.v_radps, 2048.0 * 100.0 / 4095.0 - 50.0, 1e-12);
  EXPECT_NEAR(r.t_nm, 2048.0 * 130.0 / 4095.0 - 65.0, 1e-12);
  EXPECT_TRUE(r.has_temperature);
  EXPECT_DOUBLE_EQ(r.temperature_c, 45.0);
  EXPECT_TRUE(r.has_error);
  EXPECT_EQ(r.error_code, 2);
  EXPECT_STREQ(mit::to_string(static_cast<mit::MotorError>(r.error_code)), "over-current");
  EXPECT_FALSE(r.has_voltage);
}

TEST(MitReply, SevenByteCarriesVoltageSixByteNothingMore) {
  const ActuatorConfig a = ak10();
  mit::MotorReply in;
  in.motor_id = 1;
  in.p_rad = 1.0;
  in.v_radps = -2.0;
  in.t_nm = 3.0;
  in.bus_voltage_v = 24.0;
  in.temperature_c = 50.0;
  const CanFrame f7 = mit::packReply(a, in, mit::ReplyFormat::kVoltage7);
  EXPECT_EQ(f7.dlc, 7);
  EXPECT_EQ(f7.data[6], mit::floatToUint(24.0, 0.0, 40.0, 8));
  mit::MotorReply r;
  ASSERT_EQ(mit::decodeReply(a, f7, mit::ReplyFormat::kVoltage7, r), mit::DecodeStatus::kOk);
  EXPECT_TRUE(r.has_voltage);
  EXPECT_NEAR(r.bus_voltage_v, 24.0, 40.0 / 255.0);
  EXPECT_FALSE(r.has_temperature);
  EXPECT_FALSE(r.has_error);
  const CanFrame f6 = mit::packReply(a, in, mit::ReplyFormat::kShort6);
  EXPECT_EQ(f6.dlc, 6);
  ASSERT_EQ(mit::decodeReply(a, f6, mit::ReplyFormat::kShort6, r), mit::DecodeStatus::kOk);
  EXPECT_FALSE(r.has_voltage || r.has_temperature || r.has_error);
  EXPECT_NEAR(r.p_rad, 1.0, 25.0 / 65535.0);
  EXPECT_NEAR(r.v_radps, -2.0, 100.0 / 4095.0);
  EXPECT_NEAR(r.t_nm, 3.0, 130.0 / 4095.0);
}

TEST(MitReply, StatusChecksIdLengthMotor) {
  const ActuatorConfig a = ak10();
  mit::MotorReply in;
  in.motor_id = 1;
  const CanFrame ok = mit::packReply(a, in, mit::ReplyFormat::kFull8);
  mit::MotorReply r;
  EXPECT_EQ(mit::decodeReply(a, ok, mit::ReplyFormat::kFull8, r), mit::DecodeStatus::kOk);
  EXPECT_EQ(mit::decodeReply(a, ok, mit::ReplyFormat::kShort6, r), mit::DecodeStatus::kBadLength);
  CanFrame g = ok;
  g.data[0] = 7;
  EXPECT_EQ(mit::decodeReply(a, g, mit::ReplyFormat::kFull8, r), mit::DecodeStatus::kWrongMotor);
  g = ok;
  g.id = 5;
  EXPECT_EQ(mit::decodeReply(a, g, mit::ReplyFormat::kFull8, r), mit::DecodeStatus::kNotReply);
  g = ok;
  g.error = true;
  EXPECT_EQ(mit::decodeReply(a, g, mit::ReplyFormat::kFull8, r), mit::DecodeStatus::kNotReply);
  mit::ReplyFormat fmt;
  EXPECT_FALSE(mit::replyFormatFromDlc(5, fmt));
  EXPECT_TRUE(mit::replyFormatFromDlc(7, fmt));
  EXPECT_EQ(fmt, mit::ReplyFormat::kVoltage7);
}

TEST(MitReply, PackReplyRoundTripAndTemperatureClamp) {
  const ActuatorConfig a = ak10();
  mit::MotorReply in;
  in.motor_id = 1;
  in.p_rad = -3.3;
  in.v_radps = 12.0;
  in.t_nm = -40.0;
  in.temperature_c = 300.0;
  in.error_code = 1;
  mit::MotorReply r;
  ASSERT_EQ(mit::decodeReply(a, mit::packReply(a, in, mit::ReplyFormat::kFull8), mit::ReplyFormat::kFull8, r),
            mit::DecodeStatus::kOk);
  EXPECT_NEAR(r.p_rad, -3.3, 25.0 / 65535.0);
  EXPECT_NEAR(r.v_radps, 12.0, 100.0 / 4095.0);
  EXPECT_NEAR(r.t_nm, -40.0, 130.0 / 4095.0);
  EXPECT_DOUBLE_EQ(r.temperature_c, 255.0);
  EXPECT_EQ(r.error_code, 1);
}

TEST(MitValidate, RejectsBadActuators) {
  ActuatorConfig a = ak10();
  EXPECT_NO_THROW(mit::validateActuator(a));
  a.p_min_rad = 13.0;
  EXPECT_THROW(mit::validateActuator(a), Error);
  a = ak10();
  a.master_id = 1;
  EXPECT_THROW(mit::validateActuator(a), Error);
  a = ak10();
  a.torque_limit_nm = 70.0;
  EXPECT_THROW(mit::validateActuator(a), Error);
  a = ak10();
  a.can_id = 0x300;
  EXPECT_THROW(mit::validateActuator(a), Error);
}

TEST(MotorModelFiles, BothModelsLoadWithTheirRanges) {
  const MotorModel ak10m = loadMotorModel(motorModelPath("config/arm/motors", "AK10-9"));
  EXPECT_EQ(ak10m.actuator.model, "AK10-9");
  EXPECT_DOUBLE_EQ(ak10m.actuator.v_max_radps, 50.0);
  EXPECT_DOUBLE_EQ(ak10m.actuator.t_max_nm, 65.0);
  EXPECT_EQ(ak10m.firmware.watchdog_ms, 25);
  EXPECT_EQ(ak10m.firmware.reply_format, mit::ReplyFormat::kFull8);
  const MotorModel ak80 = loadMotorModel(motorModelPath("config/arm/motors", "AK80-9"));
  EXPECT_DOUBLE_EQ(ak80.actuator.v_max_radps, 25.64);
  EXPECT_DOUBLE_EQ(ak80.actuator.t_min_nm, -18.0);
  EXPECT_DOUBLE_EQ(ak80.physics.peak_torque_nm, 18.0);
}

TEST(MotorModelFiles, RobotConfigMatchesTheDefaultMotorRanges) {
  const RobotConfig robot = loadRobotConfig("config/robot/aliengo.yaml");
  const MotorModel m = loadMotorModel(motorModelPath("config/arm/motors", robot.arm.actuator.model));
  EXPECT_DOUBLE_EQ(robot.arm.actuator.p_max_rad, m.actuator.p_max_rad);
  EXPECT_DOUBLE_EQ(robot.arm.actuator.v_max_radps, m.actuator.v_max_radps);
  EXPECT_DOUBLE_EQ(robot.arm.actuator.t_max_nm, m.actuator.t_max_nm);
  EXPECT_DOUBLE_EQ(robot.arm.actuator.kp_max, m.actuator.kp_max);
  EXPECT_DOUBLE_EQ(robot.arm.actuator.kd_max, m.actuator.kd_max);
}

TEST(MotorModelFiles, StrictLoadingNamesTheKey) {
  const std::string good = R"(actuator:
  model: X
  can_id: 1
  master_id: 0
  torque_limit_nm: 10
  position_range_rad: [-12.5, 12.5]
  velocity_range_radps: [-50, 50]
  torque_range_nm: [-18, 18]
  kp_range: [0, 500]
  kd_range: [0, 5]
firmware:
  reply_length: 7
  watchdog_ms: 25
  zero_silent_ms: 500
  zero_only_outside_motor_mode: false
physics:
  peak_torque_nm: 18
  rotor_inertia_kgm2: 0.001
  viscous_friction_nms: 0.0
  ambient_c: 25
  heating_c_per_nm2s: 0.001
  cooling_time_constant_s: 100
  over_temperature_c: 90
  bus_voltage_v: 24
)";
  const MotorModel m = loadMotorModelFromString(good, "m.yaml");
  EXPECT_EQ(m.firmware.reply_format, mit::ReplyFormat::kVoltage7);
  try {
    loadMotorModelFromString(good + "extra_key: 1\n", "m.yaml");
    FAIL() << "unknown key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("extra_key"), std::string::npos) << e.what();
  }
  std::string bad = good;
  bad.replace(bad.find("reply_length: 7"), 15, "reply_length: 5");
  try {
    loadMotorModelFromString(bad, "m.yaml");
    FAIL() << "reply length 5 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.yaml:12"), std::string::npos) << e.what();
  }
  EXPECT_THROW(motorModelPath("config/arm/motors", "../etc"), Error);
  try {
    loadMotorModelByName("config/arm/motors", "AK99");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ak10-9, ak80-9"), std::string::npos) << e.what();
  }
  EXPECT_EQ(loadMotorModelByName("config/arm/motors", "AK80-9").actuator.model, "AK80-9");
}

}  // namespace
}  // namespace locoman
