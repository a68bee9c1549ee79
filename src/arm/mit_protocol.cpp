#include "locoman/arm/mit_protocol.hpp"

#include <cmath>
#include <string>

#include "locoman/core/error.hpp"

namespace locoman::mit {
namespace {

constexpr std::uint8_t kSpecialFill = 0xFF;

double clampField(double x, double lo, double hi, std::uint8_t bit, std::uint8_t& clamped) {
  if (!std::isfinite(x)) {
    clamped |= bit | kClampNotFinite;
    // The safe value of a range is the one nearest zero (zero gain, zero torque, ...).
    return lo > 0.0 ? lo : (hi < 0.0 ? hi : 0.0);
  }
  if (x < lo) {
    clamped |= bit;
    return lo;
  }
  if (x > hi) {
    clamped |= bit;
    return hi;
  }
  return x;
}

bool isStandardData(const CanFrame& f) { return !f.extended && !f.rtr && !f.error; }

}  // namespace

const char* to_string(MotorError e) {
  switch (e) {
    case MotorError::kNone: return "none";
    case MotorError::kOverTemperature: return "over-temperature";
    case MotorError::kOverCurrent: return "over-current";
    case MotorError::kOverVoltage: return "over-voltage";
    case MotorError::kUnderVoltage: return "under-voltage";
    case MotorError::kEncoder: return "encoder";
    case MotorError::kPhaseCurrentUnbalance: return "phase-current unbalance";
  }
  return "unknown";
}

const char* to_string(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kNotReply: return "not a reply";
    case DecodeStatus::kBadLength: return "bad length";
    case DecodeStatus::kWrongMotor: return "wrong motor id";
  }
  return "unknown";
}

bool replyFormatFromDlc(int dlc, ReplyFormat& format) {
  switch (dlc) {
    case 6: format = ReplyFormat::kShort6; return true;
    case 7: format = ReplyFormat::kVoltage7; return true;
    case 8: format = ReplyFormat::kFull8; return true;
    default: return false;
  }
}

std::uint32_t floatToUint(double x, double min, double max, int bits) {
  const std::uint32_t full = (1u << bits) - 1u;
  if (!std::isfinite(x) || x <= min) return 0;
  if (x >= max) return full;
  const double u = (x - min) * static_cast<double>(full) / (max - min);
  const auto r = static_cast<std::uint32_t>(u);  // truncation, as the firmware's (int) cast
  return r > full ? full : r;
}

double uintToFloat(std::uint32_t u, double min, double max, int bits) {
  const std::uint32_t full = (1u << bits) - 1u;
  return static_cast<double>(u) * (max - min) / static_cast<double>(full) + min;
}

PackResult packCommand(const ActuatorConfig& act, const MotorCommand& cmd) {
  PackResult r;
  const double t_lo = std::fmax(act.t_min_nm, -act.torque_limit_nm);
  const double t_hi = std::fmin(act.t_max_nm, act.torque_limit_nm);
  const double p = clampField(cmd.p_des_rad, act.p_min_rad, act.p_max_rad, kClampPosition, r.clamped);
  const double v = clampField(cmd.v_des_radps, act.v_min_radps, act.v_max_radps, kClampVelocity, r.clamped);
  const double kp = clampField(cmd.kp_nm_per_rad, act.kp_min, act.kp_max, kClampKp, r.clamped);
  const double kd = clampField(cmd.kd_nms_per_rad, act.kd_min, act.kd_max, kClampKd, r.clamped);
  const double t = clampField(cmd.t_ff_nm, t_lo, t_hi, kClampTorque, r.clamped);
  const std::uint32_t pu = floatToUint(p, act.p_min_rad, act.p_max_rad, kPositionBits);
  const std::uint32_t vu = floatToUint(v, act.v_min_radps, act.v_max_radps, kVelocityBits);
  const std::uint32_t kpu = floatToUint(kp, act.kp_min, act.kp_max, kGainBits);
  const std::uint32_t kdu = floatToUint(kd, act.kd_min, act.kd_max, kGainBits);
  const std::uint32_t tu = floatToUint(t, act.t_min_nm, act.t_max_nm, kTorqueBits);
  CanFrame& f = r.frame;
  f.id = static_cast<std::uint32_t>(act.can_id);
  f.dlc = 8;
  f.data[0] = static_cast<std::uint8_t>(pu >> 8);
  f.data[1] = static_cast<std::uint8_t>(pu & 0xFF);
  f.data[2] = static_cast<std::uint8_t>(vu >> 4);
  f.data[3] = static_cast<std::uint8_t>(((vu & 0xF) << 4) | (kpu >> 8));
  f.data[4] = static_cast<std::uint8_t>(kpu & 0xFF);
  f.data[5] = static_cast<std::uint8_t>(kdu >> 4);
  f.data[6] = static_cast<std::uint8_t>(((kdu & 0xF) << 4) | (tu >> 8));
  f.data[7] = static_cast<std::uint8_t>(tu & 0xFF);
  return r;
}

bool unpackCommand(const ActuatorConfig& act, const CanFrame& f, MotorCommand& cmd) {
  if (!isStandardData(f) || f.id != static_cast<std::uint32_t>(act.can_id) || f.dlc != 8) return false;
  SpecialFrame kind;
  if (isSpecialFrame(f, kind)) return false;
  const std::uint32_t pu = (std::uint32_t{f.data[0]} << 8) | f.data[1];
  const std::uint32_t vu = (std::uint32_t{f.data[2]} << 4) | (f.data[3] >> 4);
  const std::uint32_t kpu = ((std::uint32_t{f.data[3]} & 0xF) << 8) | f.data[4];
  const std::uint32_t kdu = (std::uint32_t{f.data[5]} << 4) | (f.data[6] >> 4);
  const std::uint32_t tu = ((std::uint32_t{f.data[6]} & 0xF) << 8) | f.data[7];
  cmd.p_des_rad = uintToFloat(pu, act.p_min_rad, act.p_max_rad, kPositionBits);
  cmd.v_des_radps = uintToFloat(vu, act.v_min_radps, act.v_max_radps, kVelocityBits);
  cmd.kp_nm_per_rad = uintToFloat(kpu, act.kp_min, act.kp_max, kGainBits);
  cmd.kd_nms_per_rad = uintToFloat(kdu, act.kd_min, act.kd_max, kGainBits);
  cmd.t_ff_nm = uintToFloat(tu, act.t_min_nm, act.t_max_nm, kTorqueBits);
  return true;
}

CanFrame specialFrame(const ActuatorConfig& act, SpecialFrame kind) {
  CanFrame f;
  f.id = static_cast<std::uint32_t>(act.can_id);
  f.dlc = 8;
  for (int i = 0; i < 7; ++i) f.data[i] = kSpecialFill;
  f.data[7] = static_cast<std::uint8_t>(kind);
  return f;
}

bool isSpecialFrame(const CanFrame& f, SpecialFrame& kind) {
  if (!isStandardData(f) || f.dlc != 8) return false;
  for (int i = 0; i < 7; ++i)
    if (f.data[i] != kSpecialFill) return false;
  switch (f.data[7]) {
    case 0xFC: kind = SpecialFrame::kEnterMotorMode; return true;
    case 0xFD: kind = SpecialFrame::kExitMotorMode; return true;
    case 0xFE: kind = SpecialFrame::kSetZero; return true;
    default: return false;
  }
}

CanFrame packReply(const ActuatorConfig& act, const MotorReply& reply, ReplyFormat format) {
  std::uint8_t ignored = 0;
  const double p = clampField(reply.p_rad, act.p_min_rad, act.p_max_rad, kClampPosition, ignored);
  const double v = clampField(reply.v_radps, act.v_min_radps, act.v_max_radps, kClampVelocity, ignored);
  const double t = clampField(reply.t_nm, act.t_min_nm, act.t_max_nm, kClampTorque, ignored);
  const std::uint32_t pu = floatToUint(p, act.p_min_rad, act.p_max_rad, kPositionBits);
  const std::uint32_t vu = floatToUint(v, act.v_min_radps, act.v_max_radps, kVelocityBits);
  const std::uint32_t tu = floatToUint(t, act.t_min_nm, act.t_max_nm, kTorqueBits);
  CanFrame f;
  f.id = static_cast<std::uint32_t>(act.master_id);
  f.dlc = static_cast<std::uint8_t>(format);
  f.data[0] = static_cast<std::uint8_t>(reply.motor_id & 0xFF);
  f.data[1] = static_cast<std::uint8_t>(pu >> 8);
  f.data[2] = static_cast<std::uint8_t>(pu & 0xFF);
  f.data[3] = static_cast<std::uint8_t>(vu >> 4);
  f.data[4] = static_cast<std::uint8_t>(((vu & 0xF) << 4) | (tu >> 8));
  f.data[5] = static_cast<std::uint8_t>(tu & 0xFF);
  if (format == ReplyFormat::kFull8) {
    double c = std::isfinite(reply.temperature_c) ? std::round(reply.temperature_c) : 255.0;
    c = c < 0.0 ? 0.0 : (c > 255.0 ? 255.0 : c);
    f.data[6] = static_cast<std::uint8_t>(c);
    f.data[7] = reply.error_code;
  } else if (format == ReplyFormat::kVoltage7) {
    f.data[6] = static_cast<std::uint8_t>(floatToUint(reply.bus_voltage_v, 0.0, kVoltageMaxV, kVoltageBits));
  }
  return f;
}

DecodeStatus decodeReply(const ActuatorConfig& act, const CanFrame& f, ReplyFormat expected, MotorReply& reply) {
  if (!isStandardData(f) || f.id != static_cast<std::uint32_t>(act.master_id)) return DecodeStatus::kNotReply;
  if (f.dlc != static_cast<std::uint8_t>(expected)) return DecodeStatus::kBadLength;
  if (f.data[0] != static_cast<std::uint8_t>(act.can_id & 0xFF)) return DecodeStatus::kWrongMotor;
  const std::uint32_t pu = (std::uint32_t{f.data[1]} << 8) | f.data[2];
  const std::uint32_t vu = (std::uint32_t{f.data[3]} << 4) | (f.data[4] >> 4);
  const std::uint32_t tu = ((std::uint32_t{f.data[4]} & 0xF) << 8) | f.data[5];
  MotorReply r;
  r.motor_id = f.data[0];
  r.p_rad = uintToFloat(pu, act.p_min_rad, act.p_max_rad, kPositionBits);
  r.v_radps = uintToFloat(vu, act.v_min_radps, act.v_max_radps, kVelocityBits);
  r.t_nm = uintToFloat(tu, act.t_min_nm, act.t_max_nm, kTorqueBits);
  if (expected == ReplyFormat::kFull8) {
    r.has_temperature = true;
    r.temperature_c = f.data[6];
    r.has_error = true;
    r.error_code = f.data[7];
  } else if (expected == ReplyFormat::kVoltage7) {
    r.has_voltage = true;
    r.bus_voltage_v = uintToFloat(f.data[6], 0.0, kVoltageMaxV, kVoltageBits);
  }
  reply = r;
  return DecodeStatus::kOk;
}

void validateActuator(const ActuatorConfig& a) {
  auto range = [&](const char* name, double lo, double hi) {
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi))
      throw Error(std::string("actuator '") + a.model + "': " + name + " range must have min < max");
  };
  range("position", a.p_min_rad, a.p_max_rad);
  range("velocity", a.v_min_radps, a.v_max_radps);
  range("torque", a.t_min_nm, a.t_max_nm);
  range("kp", a.kp_min, a.kp_max);
  range("kd", a.kd_min, a.kd_max);
  if (a.can_id < 0 || a.can_id > 0x7FF || a.master_id < 0 || a.master_id > 0x7FF)
    throw Error("actuator '" + a.model + "': can_id and master_id must be 11-bit identifiers");
  if (a.can_id == a.master_id) throw Error("actuator '" + a.model + "': master_id must differ from can_id");
  if (a.can_id > 0xFF)
    throw Error("actuator '" + a.model + "': can_id must fit the reply's one-byte motor id (<= 255)");
  if (!(a.torque_limit_nm > 0.0) || a.torque_limit_nm > a.t_max_nm || -a.torque_limit_nm < a.t_min_nm)
    throw Error("actuator '" + a.model + "': torque_limit_nm must be positive and inside the torque range");
}

}  // namespace locoman::mit
