#include "mission_run_end.hpp"

#include <utility>

namespace locoman {

MissionRunEnd::MissionRunEnd(const MissionController& mc, Limits limits, const volatile std::sig_atomic_t* stop_flag,
                             std::function<void()> request_stop, std::uint64_t reserve_ticks)
    : mc_(mc), limits_(limits), stop_flag_(stop_flag), request_stop_(std::move(request_stop)) {
  tick_ns_.reserve(static_cast<std::size_t>(reserve_ticks) + 1);
  tick_cpu_ns_.reserve(static_cast<std::size_t>(reserve_ticks) + 1);
}

bool MissionRunEnd::armOff() const {
  const ArmDriver* arm = mc_.armDriver();
  return !arm || arm->state() == ArmState::kDisabled;
}

bool MissionRunEnd::missionEnded() const {
  const MissionStatus st = mc_.missionState().status;
  return st != MissionStatus::kRunning && st != MissionStatus::kNotStarted;
}

bool MissionRunEnd::beforeCycle(std::uint64_t ticks) {
  if (!cut_ && ticks >= limits_.mission_ticks) {
    if (stop_requested_ || missionEnded()) return false;
    cut_ = true;
    cut_ticks_ = ticks;
    cut_state_ = mc_.missionState();
    if (armOff()) return false;
    request_stop_();
  }
  if (cut_ && armOff()) return false;
  if (!stop_requested_ && !cut_ && stop_flag_ && *stop_flag_) {
    stop_requested_ = true;
    request_stop_();
  }
  return true;
}

bool MissionRunEnd::afterCycle(std::uint64_t ticks, std::int64_t wall_ns, std::int64_t cpu_ns) {
  tick_ns_.push_back(wall_ns);
  tick_cpu_ns_.push_back(cpu_ns);
  if (!ended_ && missionEnded()) {
    ended_ = true;
    end_tick_ = ticks;
  }
  // A stop request: the run ends as soon as the safe stop has disabled the arm motor (its damped hold,
  // abort_arm_disable_s); the post-mission hold that judges a mission's end is not waited out (an
  // operator who stops a program expects it to end).
  const std::uint64_t end_hold_ticks = stop_requested_ ? 0 : limits_.hold_ticks;
  return !(ended_ && ticks >= end_tick_ + end_hold_ticks && (armOff() || ticks >= end_tick_ + limits_.arm_wait_ticks));
}

}  // namespace locoman
