#pragma once
/// @file
/// The monotonic clock, for what happens outside the controller: real-time
/// pacing of the cycle loop and latency measurement in hardware backends.
/// Never called from a Controller::step (the layering test allows the clock
/// only in the file that implements this header).

#include <cstdint>

namespace locoman {

/// CLOCK_MONOTONIC in nanoseconds.
std::int64_t monotonicClockNs();
/// CLOCK_THREAD_CPUTIME_ID in nanoseconds: the CPU time of the calling thread
/// (compute without the time the scheduler gave to other processes).
std::int64_t threadCpuTimeNs();
/// Sleeps until the monotonic clock reaches `t_ns` (absolute; retried on signals).
void sleepUntilMonotonicNs(std::int64_t t_ns);

}  // namespace locoman
