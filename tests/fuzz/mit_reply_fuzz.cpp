// The MIT reply decoder (the arm driver's side) on arbitrary frames, in every
// reply format. Properties: decoded values are finite and inside the
// actuator's ranges; a frame the decoder accepts re-encodes to the same length.
#include <cmath>

#include "fuzz_support.hpp"
#include "locoman/arm/mit_protocol.hpp"
#include "locoman/arm/motor_model.hpp"

namespace {
locoman::ActuatorConfig g_act;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_act = locoman::loadMotorModel("config/arm/motors/ak10-9.yaml").actuator;
  return 0;
}

LOCOMAN_FUZZ_TEXT(text) {
  if (text.size() < 6) return;
  const auto* b = reinterpret_cast<const std::uint8_t*>(text.data());
  locoman::CanFrame f;
  f.id = (static_cast<std::uint32_t>(b[0]) << 8 | b[1]) & 0x7FF;
  if (b[2] & 0x80) f.id = 0;  // mostly the master id, so the decoder gets past the id check
  f.extended = b[2] & 0x40;
  f.rtr = b[2] & 0x20;
  f.error = b[2] & 0x10;
  f.dlc = static_cast<std::uint8_t>(b[3] % 9);
  for (std::size_t i = 0; i < 8 && 4 + i < text.size(); ++i) f.data[i] = b[4 + i];
  for (auto fmt : {locoman::mit::ReplyFormat::kShort6, locoman::mit::ReplyFormat::kVoltage7,
                   locoman::mit::ReplyFormat::kFull8}) {
    locoman::mit::MotorReply r;
    if (locoman::mit::decodeReply(g_act, f, fmt, r) != locoman::mit::DecodeStatus::kOk) continue;
    if (!std::isfinite(r.p_rad) || r.p_rad < g_act.p_min_rad - 1e-9 || r.p_rad > g_act.p_max_rad + 1e-9)
      locoman::fuzz::finding("reply position outside the range");
    if (!std::isfinite(r.v_radps) || r.v_radps < g_act.v_min_radps - 1e-9 || r.v_radps > g_act.v_max_radps + 1e-9)
      locoman::fuzz::finding("reply velocity outside the range");
    if (!std::isfinite(r.t_nm) || r.t_nm < g_act.t_min_nm - 1e-9 || r.t_nm > g_act.t_max_nm + 1e-9)
      locoman::fuzz::finding("reply torque outside the range");
    const locoman::CanFrame again = locoman::mit::packReply(g_act, r, fmt);
    if (again.dlc != f.dlc || again.id != f.id) locoman::fuzz::finding("reply does not re-encode to its length / id");
  }
}
