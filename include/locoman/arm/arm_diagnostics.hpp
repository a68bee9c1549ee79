#pragma once
/// @file
/// The arm driver's diagnostics block carried in every CycleOutput (owned by the arm layer).

#include <cstdint>

#include "locoman/core/field_visitor.hpp"

namespace locoman {

enum class ArmState : std::int32_t;  // arm/arm_driver.hpp
EnumNames enumNames(ArmState);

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

/// Every field once, for the log codec (append new fields at the end).
inline void visit(FieldVisitor& v, ArmDiagnostics& d) {
  visitEnumAs<ArmState>(v, {"state"}, d.state);
  v.field({"fault_flags"}, d.fault_flags);
  v.field({"frames_sent"}, d.frames_sent);
  v.field({"replies_ok"}, d.replies_ok);
  v.field({"replies_missed"}, d.replies_missed);
  v.field({"bad_id"}, d.bad_id);
  v.field({"bad_length"}, d.bad_length);
  v.field({"comm_lost_events"}, d.comm_lost_events);
  v.field({"motor_error_events"}, d.motor_error_events);
  v.field({"bus_off_events"}, d.bus_off_events);
  v.field({"foreign_frames"}, d.foreign_frames);
  v.field({"clamped_commands"}, d.clamped_commands);
  v.field({"tx_overflow"}, d.tx_overflow);
  v.field({"zeroings"}, d.zeroings);
  v.field({"last_error_code"}, d.last_error_code);
  v.field({"reply_valid"}, d.reply_valid);
  v.field({"q_rad"}, d.q_rad);
  v.field({"qd_radps"}, d.qd_radps);
  v.field({"tau_nm"}, d.tau_nm);
  v.field({"temperature_c"}, d.temperature_c);
}

}  // namespace locoman
