#include "locoman/runtime/cycle_loop.hpp"

#include "locoman/core/error.hpp"
#include "locoman/runtime/monotonic_clock.hpp"

namespace locoman {

CycleLoop::CycleLoop(IoBackend& backend, Controller& controller, LoopOptions options)
    : backend_(backend), controller_(controller), options_(options), tick_(options.first_tick) {}

void CycleLoop::addObserver(CycleObserver* observer) { observers_.push_back(observer); }

bool CycleLoop::stepOnce() {
  if (!backend_.read(tick_, in_)) return false;
  in_.tick = tick_;
  backend_.readTruth(truth_);  // for the observers; the controller sees only in_
  controller_.step(in_, out_);
  out_.tick = tick_;
  for (CycleObserver* o : observers_) o->onCycle(in_, truth_, out_);
  backend_.write(out_);
  ++tick_;
  ++stats_.ticks;
  return true;
}

LoopStats CycleLoop::run() {
  if (options_.max_ticks == 0 && !options_.unbounded)
    throw Error("cycle loop: max_ticks is 0 (a duration shorter than one tick?); set LoopOptions::unbounded "
                "to run until the backend ends");
  if (options_.period_ns < 1) throw Error("cycle loop: period_ns must be >= 1");
  const bool realtime = options_.pacing == Pacing::kRealTime;
  std::int64_t deadline = realtime ? monotonicClockNs() + options_.period_ns : 0;
  while (options_.max_ticks == 0 || stats_.ticks < options_.max_ticks) {
    if (options_.stop_flag && *options_.stop_flag) {
      stopped_ = true;
      break;
    }
    if (options_.condition && !options_.condition->beforeCycle(stats_.ticks)) break;
    const bool timed = realtime || options_.time_cycles;
    const std::int64_t start = timed ? monotonicClockNs() : 0;
    const std::int64_t cpu_start = options_.time_cycles ? threadCpuTimeNs() : 0;
    if (!stepOnce()) break;
    const std::int64_t now = timed ? monotonicClockNs() : 0;
    if (realtime && now - start > stats_.worst_cycle_ns) stats_.worst_cycle_ns = now - start;
    if (options_.condition) {
      const std::int64_t cpu_ns = options_.time_cycles ? threadCpuTimeNs() - cpu_start : 0;
      if (!options_.condition->afterCycle(stats_.ticks, options_.time_cycles ? now - start : 0, cpu_ns)) break;
    }
    if (realtime) {
      if (now > deadline) {
        ++stats_.overruns;
        // Re-anchor instead of bursting to catch up: a late cycle is late once.
        deadline = now + options_.period_ns;
      } else {
        sleepUntilMonotonicNs(deadline);
        deadline += options_.period_ns;
      }
    }
  }
  return stats_;
}

}  // namespace locoman
