// The MIT command decoder on the motor's side: unpackCommand / isSpecialFrame
// and the simulated motor's firmware model consuming a stream of arbitrary
// frames (13 input bytes each). Properties: decoded commands are finite; the
// motor's replies are valid CAN frames; its state stays finite.
#include <cmath>

#include "fuzz_support.hpp"
#include "locoman/arm/mit_protocol.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/core/tick.hpp"
#include "sim/sim_motor.hpp"

namespace {
locoman::MotorModel g_model;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_model = locoman::loadMotorModel("config/arm/motors/ak10-9.yaml");
  return 0;
}

LOCOMAN_FUZZ_TEXT(text) {
  const auto* b = reinterpret_cast<const std::uint8_t*>(text.data());
  locoman::sim::SimMotor motor(g_model);
  std::uint64_t now_us = 0;
  for (std::size_t at = 0; at + 13 <= text.size(); at += 13) {
    locoman::CanFrame f;
    f.id = (static_cast<std::uint32_t>(b[at]) << 8 | b[at + 1]) & 0x7FF;
    if (b[at + 2] & 0x80) f.id = static_cast<std::uint32_t>(g_model.actuator.can_id);
    f.rtr = b[at + 2] & 0x20;
    f.error = b[at + 2] & 0x10;
    f.dlc = static_cast<std::uint8_t>(b[at + 3] % 9);
    for (int i = 0; i < 8; ++i) f.data[i] = b[at + 5 + i];
    now_us += 1 + b[at + 4] * 100;
    locoman::mit::MotorCommand cmd;
    if (locoman::mit::unpackCommand(g_model.actuator, f, cmd)) {
      for (double v : {cmd.p_des_rad, cmd.v_des_radps, cmd.kp_nm_per_rad, cmd.kd_nms_per_rad, cmd.t_ff_nm})
        if (!std::isfinite(v)) locoman::fuzz::finding("decoded command is not finite");
    }
    locoman::mit::SpecialFrame kind;
    locoman::mit::isSpecialFrame(f, kind);
    locoman::CanFrame reply;
    if (motor.onFrame(now_us, f, reply) && !locoman::isValidCanFrame(reply))
      locoman::fuzz::finding("motor replied with an invalid frame");
    const double q = (b[at + 5] - 128) * 0.05;
    if (!std::isfinite(motor.update(now_us, q, 0.0, locoman::kTickSeconds)))
      locoman::fuzz::finding("motor torque is not finite");
  }
}
