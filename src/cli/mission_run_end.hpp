#pragma once
// The end of a `locoman run` (the CycleLoop's LoopCondition): the mission, then the post-mission
// hold, then the wait for the arm driver's disable sequence (bounded); a stop request (SIGINT /
// SIGTERM) or the --max-seconds limit with the mission still running become an operator abort in
// the cycle input, and the run steps on until the arm motor is off. Every cycle's compute time is
// kept for the summary's tick_compute_* / tick_cpu_* figures.

#include <csignal>
#include <cstdint>
#include <functional>
#include <vector>

#include "locoman/manipulation/mission_controller.hpp"
#include "locoman/runtime/cycle_loop.hpp"

namespace locoman {

class MissionRunEnd final : public LoopCondition {
 public:
  struct Limits {
    std::uint64_t mission_ticks = 0;   ///< --max-seconds: the cut with the mission still running
    std::uint64_t hold_ticks = 0;      ///< the post-mission hold
    std::uint64_t arm_wait_ticks = 0;  ///< after the mission's end, the bound of the wait for the arm motor off
  };
  /// `request_stop` puts the operator's stop into the next cycle input; `stop_flag`: the signal handler's flag.
  MissionRunEnd(const MissionController& mc, Limits limits, const volatile std::sig_atomic_t* stop_flag,
                std::function<void()> request_stop, std::uint64_t reserve_ticks);

  bool beforeCycle(std::uint64_t ticks) override;
  bool afterCycle(std::uint64_t ticks, std::int64_t wall_ns, std::int64_t cpu_ns) override;

  bool stopRequested() const { return stop_requested_; }
  std::uint64_t endTick() const { return end_tick_; }     ///< ticks run when the mission ended (0: it did not)
  bool cut() const { return cut_; }                       ///< --max-seconds reached with the mission still running
  std::uint64_t cutTicks() const { return cut_ticks_; }   ///< the ticks run when it was
  const MissionState& cutState() const { return cut_state_; }  ///< the mission then
  const std::vector<std::int64_t>& tickNs() const { return tick_ns_; }
  const std::vector<std::int64_t>& tickCpuNs() const { return tick_cpu_ns_; }

 private:
  bool armOff() const;
  bool missionEnded() const;

  const MissionController& mc_;
  Limits limits_;
  const volatile std::sig_atomic_t* stop_flag_;
  std::function<void()> request_stop_;
  bool stop_requested_ = false;
  bool ended_ = false;
  std::uint64_t end_tick_ = 0;
  bool cut_ = false;
  std::uint64_t cut_ticks_ = 0;
  MissionState cut_state_;
  std::vector<std::int64_t> tick_ns_;
  std::vector<std::int64_t> tick_cpu_ns_;  // the same ticks in thread CPU time (no preemption by other processes)
};

}  // namespace locoman
