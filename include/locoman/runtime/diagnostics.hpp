#pragma once
/// @file
/// Fixed-size diagnostics carried in every CycleOutput. Each layer owns one
/// block, defined in that layer's folder; counters are cumulative since start.

#include <cstdint>

#include "locoman/arm/arm_diagnostics.hpp"
#include "locoman/locomotion/locomotion_diagnostics.hpp"
#include "locoman/mpc/mpc_diagnostics.hpp"

namespace locoman {

struct Diagnostics {
  MpcDiagnostics mpc;
  ArmDiagnostics arm;
  LocomotionDiagnostics loco;
  std::uint32_t events = 0;          ///< bit mask of events raised this tick
};

/// Every field once, for the log codec (append new fields at the end).
inline void visit(FieldVisitor& v, Diagnostics& d) {
  visitStruct(v, "mpc", d.mpc);
  visitStruct(v, "arm", d.arm);
  visitStruct(v, "loco", d.loco);
  v.field({"events"}, d.events);
}

}  // namespace locoman
