#pragma once
/// @file
/// The arm motor's side of a run's candump log (DIR/can.log): the data of
/// every frame sent to the motor (id 001), and the MIT zero command as the
/// same hex text, for tests that check how a run left the motor (its last
/// frames must be the zero command, then exit motor mode FD).

#include <cstdio>
#include <string>
#include <vector>

#include "locoman/arm/mit_protocol.hpp"
#include "locoman/arm/motor_model.hpp"

namespace locoman::test {

/// The exit-motor-mode frame's data (MIT mini-cheetah special command FD).
inline const char* kExitMotorModeHex = "FFFFFFFFFFFFFFFD";

/// Data (hex, as candump writes it) of every frame to the motor, in order.
inline std::vector<std::string> framesToMotor(const std::string& can_log) {
  std::vector<std::string> v;
  std::size_t p = 0;
  while ((p = can_log.find(" 001#", p)) != std::string::npos) {
    const std::size_t end = can_log.find('\n', p);
    v.push_back(can_log.substr(p + 5, end - p - 5));
    p = end;
  }
  return v;
}

/// The zero command (position, velocity, gains and torque 0) of the shipped motor model, as hex.
inline std::string zeroCommandHex(const std::string& motor_model = "config/arm/motors/ak10-9.yaml") {
  const MotorModel model = loadMotorModel(motor_model);
  const CanFrame zero = mit::packCommand(model.actuator, mit::MotorCommand{}).frame;
  char hex[17] = {};
  for (int i = 0; i < 8; ++i) std::snprintf(hex + 2 * i, 3, "%02X", zero.data[static_cast<std::size_t>(i)]);
  return hex;
}

}  // namespace locoman::test
