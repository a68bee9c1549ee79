#pragma once
/// @file
/// Fixed-size diagnostics carried in every CycleOutput. Each layer owns one
/// block; counters are cumulative since start.

#include <cstdint>

namespace locoman {

struct MpcDiagnostics {
  std::uint32_t solves = 0;          ///< MPC solves attempted
  std::uint32_t failures = 0;        ///< failed or iteration-capped solves (previous plan reused)
  std::int32_t last_status = 0;      ///< solver status of the latest solve (0 = ok)
  std::int32_t last_iterations = 0;
  double last_cost = 0.0;
};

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
  double q_rad = 0.0;
  double qd_radps = 0.0;
  double tau_nm = 0.0;
  double temperature_c = 0.0;
};

struct Diagnostics {
  MpcDiagnostics mpc;
  ArmDiagnostics arm;
  std::uint32_t events = 0;          ///< bit mask of events raised this tick
};

}  // namespace locoman
