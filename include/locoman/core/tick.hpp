#pragma once
/// @file
/// The one base tick of the system, defined once. The controller, the
/// simulator's ODE step, the virtual CAN bus and the real-time loop all run
/// at this period; configuration files that mention a tick (locomotion.yaml
/// tick_s, stand.yaml tick_rate_hz) are checked against it, never trusted.
/// Durations given by a user are converted with ticksForSeconds-style checks
/// (cli Args::getDurationTicks) and bounded by kMaxRunSeconds.

#include <cstdint>

namespace locoman {

constexpr std::int64_t kTickNs = 1'000'000;                       ///< 1 kHz
constexpr double kTickSeconds = static_cast<double>(kTickNs) * 1e-9;
constexpr double kTickRateHz = 1e9 / static_cast<double>(kTickNs);

/// Longest simulated run any command accepts (one hour of ticks: the run
/// report preallocates one row per 10 ticks, about 60 MB at this bound).
constexpr double kMaxRunSeconds = 3600.0;

}  // namespace locoman
