#pragma once
/// @file
/// The arm driver's diagnostics block carried in every CycleOutput (owned by the arm layer).

#include <cstdint>

namespace locoman {

struct ArmDiagnostics {
  std::int32_t state = 0;            ///< arm driver state (see arm/arm_driver.hpp)
  std::uint32_t fault_flags = 0;     ///< latched faults, bit mask
  std::uint32_t frames_sent = 0;
  std::uint32_t replies_ok = 0;
  std::uint32_t replies_missed = 0;  ///< ticks without the expected reply
  std::uint32_t bad_id = 0;          ///< replies from an unexpected motor ID
  std::uint32_t bad_length = 0;      ///< replies with a wrong DLC
  std::uint32_t comm_lost_events = 0;
  std::uint32_t motor_error_events = 0;
  std::uint32_t bus_off_events = 0;
  std::uint32_t foreign_frames = 0;  ///< frames on other ids (other bus users), ignored
  std::uint32_t clamped_commands = 0;///< commands with a field clamped to its range
  std::uint32_t tx_overflow = 0;     ///< frames the driver could not append to the tx list
  std::uint32_t zeroings = 0;        ///< completed set-zero procedures
  std::uint32_t last_error_code = 0; ///< motor error byte of the latest reply
  std::uint32_t reply_valid = 0;     ///< 1 once a reply has been decoded
  double q_rad = 0.0;
  double qd_radps = 0.0;
  double tau_nm = 0.0;
  double temperature_c = 0.0;
};

}  // namespace locoman
