#include "locoman/runtime/cycle_loop.hpp"

#include <time.h>

namespace locoman {
namespace {

std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleepUntilNs(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = t_ns / 1'000'000'000;
  ts.tv_nsec = t_ns % 1'000'000'000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

}  // namespace

CycleLoop::CycleLoop(IoBackend& backend, Controller& controller, LoopOptions options)
    : backend_(backend), controller_(controller), options_(options), tick_(options.first_tick) {}

void CycleLoop::addObserver(CycleObserver* observer) { observers_.push_back(observer); }

bool CycleLoop::stepOnce() {
  if (!backend_.read(tick_, in_)) return false;
  in_.tick = tick_;
  controller_.step(in_, out_);
  out_.tick = tick_;
  for (CycleObserver* o : observers_) o->onCycle(in_, out_);
  backend_.write(out_);
  ++tick_;
  ++stats_.ticks;
  return true;
}

LoopStats CycleLoop::run() {
  const bool realtime = options_.pacing == Pacing::kRealTime;
  std::int64_t deadline = realtime ? monotonicNs() + options_.period_ns : 0;
  while (options_.max_ticks == 0 || stats_.ticks < options_.max_ticks) {
    const std::int64_t start = realtime ? monotonicNs() : 0;
    if (!stepOnce()) break;
    if (realtime) {
      const std::int64_t now = monotonicNs();
      if (now - start > stats_.worst_cycle_ns) stats_.worst_cycle_ns = now - start;
      if (now > deadline) {
        ++stats_.overruns;
        // Re-anchor instead of bursting to catch up: a late cycle is late once.
        deadline = now + options_.period_ns;
      } else {
        sleepUntilNs(deadline);
        deadline += options_.period_ns;
      }
    }
  }
  return stats_;
}

}  // namespace locoman
