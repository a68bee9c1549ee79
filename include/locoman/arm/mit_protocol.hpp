#pragma once
/// @file
/// The MIT mini-cheetah motor CAN protocol (T-Motor AK series, Katz STM32
/// firmware): command packing with clamping, reply decoding (6, 7 and 8 byte
/// variants) and the three special frames. Pure functions on fixed-size
/// frames; nothing here allocates, so all of it may run on the 1 kHz path.
///
/// Frame layouts (shared reference, section 3):
///   command, DLC 8, ID = motor id:
///     b0 = p[15:8], b1 = p[7:0], b2 = v[11:4], b3 = v[3:0]<<4 | kp[11:8],
///     b4 = kp[7:0], b5 = kd[11:4], b6 = kd[3:0]<<4 | t[11:8], b7 = t[7:0]
///   reply, ID = master id:
///     b0 = motor id, b1-2 = p (16 bit), b3 = v[11:4], b4 = v[3:0]<<4 | t[11:8],
///     b5 = t[7:0]; 8 byte: b6 = temperature (degC), b7 = error code;
///     7 byte: b6 = bus voltage over 0-40 V; 6 byte: nothing more.
///   special, DLC 8: FF FF FF FF FF FF FF {FC enter, FD exit, FE set zero}.

#include <cstdint>

#include "locoman/can/can_frame.hpp"
#include "locoman/config/robot_config.hpp"

namespace locoman::mit {

constexpr int kPositionBits = 16;
constexpr int kVelocityBits = 12;
constexpr int kGainBits = 12;
constexpr int kTorqueBits = 12;
constexpr int kVoltageBits = 8;
constexpr double kVoltageMaxV = 40.0;  ///< 7-byte reply: bus voltage over [0, 40] V

/// Motor error codes in byte 7 of the 8-byte reply (T-Motor AK firmware).
enum class MotorError : std::uint8_t {
  kNone = 0,
  kOverTemperature = 1,
  kOverCurrent = 2,
  kOverVoltage = 3,
  kUnderVoltage = 4,
  kEncoder = 5,
  kPhaseCurrentUnbalance = 6,
};
/// Short name of an error code ("over-temperature"; "unknown" beyond 6).
const char* to_string(MotorError e);

/// The three special frames.
enum class SpecialFrame : std::uint8_t {
  kEnterMotorMode = 0xFC,
  kExitMotorMode = 0xFD,
  kSetZero = 0xFE,
};

/// One MIT command: tau = kp (p_des - p) + kd (v_des - v) + t_ff.
struct MotorCommand {
  double p_des_rad = 0.0;
  double v_des_radps = 0.0;
  double kp_nm_per_rad = 0.0;
  double kd_nms_per_rad = 0.0;
  double t_ff_nm = 0.0;
};

/// Bits of PackResult::clamped: which fields were outside their range.
enum ClampBits : std::uint8_t {
  kClampPosition = 1u << 0,
  kClampVelocity = 1u << 1,
  kClampKp = 1u << 2,
  kClampKd = 1u << 3,
  kClampTorque = 1u << 4,
  kClampNotFinite = 1u << 5,  ///< a NaN/inf field was replaced by the range's safe value
};

/// Reply formats by data length.
enum class ReplyFormat : std::uint8_t {
  kShort6 = 6,     ///< older firmware: id, p, v, t
  kVoltage7 = 7,   ///< Katz STM32 firmware: + bus voltage
  kFull8 = 8,      ///< T-Motor AK firmware: + temperature, error code
};
/// Maps a DLC of 6, 7 or 8 to its format; returns false otherwise.
bool replyFormatFromDlc(int dlc, ReplyFormat& format);

/// One decoded reply. Fields the format does not carry keep their defaults
/// and the matching has_* flag is false.
struct MotorReply {
  int motor_id = 0;
  double p_rad = 0.0;
  double v_radps = 0.0;
  double t_nm = 0.0;
  bool has_temperature = false;
  double temperature_c = 0.0;
  bool has_error = false;
  std::uint8_t error_code = 0;
  bool has_voltage = false;
  double bus_voltage_v = 0.0;
};

enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kNotReply,     ///< not a data frame on the master id (error/RTR/extended/other id)
  kBadLength,    ///< DLC is not the expected reply length
  kWrongMotor,   ///< byte 0 names another motor
};
const char* to_string(DecodeStatus s);

/// Float -> unsigned with the firmware formula
/// u = (int)((x - min) * ((1 << bits) - 1) / (max - min)), after clamping x to
/// [min, max] (the firmware does not clamp; an unclamped value would wrap).
/// A non-finite x maps to min. Requires min < max and 1 <= bits <= 16.
std::uint32_t floatToUint(double x, double min, double max, int bits);
/// Unsigned -> float: x = u (max - min) / ((1 << bits) - 1) + min.
double uintToFloat(std::uint32_t u, double min, double max, int bits);

/// Result of packing a command.
struct PackResult {
  CanFrame frame;
  std::uint8_t clamped = 0;  ///< ClampBits of the fields that were out of range
};

/// Packs a command for the motor `act.can_id`, clamping each field to the
/// configured range; the feed-forward torque is additionally clamped to
/// +-act.torque_limit_nm (the driver's own limit, inside the CAN range).
PackResult packCommand(const ActuatorConfig& act, const MotorCommand& cmd);
/// Decodes a command frame (the motor's side). Returns false unless the frame
/// is a standard 8-byte data frame on act.can_id that is not a special frame.
bool unpackCommand(const ActuatorConfig& act, const CanFrame& frame, MotorCommand& cmd);

/// The special frame `kind` addressed to act.can_id.
CanFrame specialFrame(const ActuatorConfig& act, SpecialFrame kind);
/// True if `frame` is one of the special frames (any id); `kind` is set.
bool isSpecialFrame(const CanFrame& frame, SpecialFrame& kind);

/// Encodes a reply of the given format on act.master_id (the motor's side).
/// Values are clamped to the ranges; the temperature is rounded and clamped
/// to [0, 255] degC, the voltage to [0, 40] V.
CanFrame packReply(const ActuatorConfig& act, const MotorReply& reply, ReplyFormat format);
/// Decodes a reply expected in `expected` format from motor act.can_id.
/// Checks, in order: a standard data frame on act.master_id (else kNotReply),
/// DLC (else kBadLength), byte 0 (else kWrongMotor). `reply` is filled only on kOk.
DecodeStatus decodeReply(const ActuatorConfig& act, const CanFrame& frame, ReplyFormat expected,
                         MotorReply& reply);

/// Validates an actuator's ranges for packing (min < max, ids 11-bit and
/// distinct, torque limit inside the torque range); throws Error naming the field.
void validateActuator(const ActuatorConfig& act);

}  // namespace locoman::mit
