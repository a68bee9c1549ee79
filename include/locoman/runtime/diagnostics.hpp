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

}  // namespace locoman
