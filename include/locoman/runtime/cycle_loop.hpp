#pragma once
/// @file
/// The fixed-cycle loop: moves records between an IO backend and a
/// controller at the 1 kHz base tick. In simulation it never reads a clock;
/// in real-time pacing mode it sleeps to the monotonic clock between cycles
/// (outside the controller) and counts overruns. A run's own end (a mission's
/// post-mission hold, a stop turned into an operator abort) is a LoopCondition.

#include <csignal>
#include <cstdint>
#include <vector>

#include "locoman/core/tick.hpp"
#include "locoman/runtime/controller.hpp"

namespace locoman {

enum class Pacing {
  kAsFastAsPossible,  ///< simulation and replay: no clock at all
  kRealTime,          ///< hardware: one cycle per period of the monotonic clock
};

/// A run's own end, asked around every cycle of CycleLoop::run() (LoopOptions::condition): e.g. a
/// mission run that holds on for its post-mission time after the mission ends, and turns a stop
/// request into an operator abort instead of ending at once.
class LoopCondition {
 public:
  virtual ~LoopCondition() = default;
  /// Before a cycle, `ticks` cycles run so far: false ends the run (no cycle). May change the
  /// backend's next input (the operator command).
  virtual bool beforeCycle(std::uint64_t ticks) = 0;
  /// After it (`ticks` now counts it): false ends the run before the pacing sleep. `wall_ns`,
  /// `cpu_ns`: the cycle's compute time (read, step, observers, write) on the monotonic clock and
  /// in the thread's CPU time, with LoopOptions::time_cycles (else 0).
  virtual bool afterCycle(std::uint64_t ticks, std::int64_t wall_ns, std::int64_t cpu_ns) = 0;
};

struct LoopOptions {
  std::uint64_t first_tick = 0;
  /// Ticks run() runs. 0 is an error unless `unbounded` is set: a duration
  /// that rounded to no ticks must never mean "forever".
  std::uint64_t max_ticks = 0;
  /// Explicitly allows max_ticks == 0: run until the backend ends (hardware
  /// until stopped, replay until the log ends).
  bool unbounded = false;
  Pacing pacing = Pacing::kAsFastAsPossible;
  std::int64_t period_ns = kTickNs;      ///< the one base tick (core/tick.hpp)
  /// When set, run() ends before the next cycle once it is non-zero (a signal
  /// handler's flag; the loop returns normally so observers can close logs).
  const volatile std::sig_atomic_t* stop_flag = nullptr;
  /// The run's own end condition (not owned; null: none).
  LoopCondition* condition = nullptr;
  /// Measures every cycle's compute time for the condition (reads the clocks around each cycle, outside
  /// the controller, also when not paced).
  bool time_cycles = false;
};

struct LoopStats {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;            ///< real-time cycles that missed their deadline
  std::int64_t worst_cycle_ns = 0;       ///< real-time mode only
};

class CycleLoop {
 public:
  CycleLoop(IoBackend& backend, Controller& controller, LoopOptions options);
  /// Adds an observer (not owned); call before run().
  void addObserver(CycleObserver* observer);
  /// The options run() uses; change them before run() (first_tick is taken at construction).
  LoopOptions& options() { return options_; }
  /// Runs until max_ticks or the backend ends; returns the statistics.
  /// Throws Error if max_ticks is 0 without `unbounded`, or period_ns < 1.
  LoopStats run();
  /// Runs exactly one cycle; returns false if the backend has ended.
  bool stepOnce();
  const CycleInput& lastInput() const { return in_; }
  const CycleOutput& lastOutput() const { return out_; }
  /// The backend's truth of the last cycle (valid = false without one).
  const SimTruth& lastTruth() const { return truth_; }
  /// True if run() ended because of LoopOptions::stop_flag.
  bool stopped() const { return stopped_; }
  std::uint64_t nextTick() const { return tick_; }

 private:
  IoBackend& backend_;
  Controller& controller_;
  LoopOptions options_;
  std::vector<CycleObserver*> observers_;
  CycleInput in_;
  CycleOutput out_;
  SimTruth truth_;
  std::uint64_t tick_ = 0;
  LoopStats stats_;
  bool stopped_ = false;
};

}  // namespace locoman
