#include "hil/socketcan_sim_motor.hpp"

#include <poll.h>

#include <cerrno>

#include "locoman/core/error.hpp"
#include "locoman/runtime/monotonic_clock.hpp"

namespace locoman::hil {
SocketCanSimMotor::SocketCanSimMotor(SocketCanBus& bus, sim::SimMotor& motor, sim::ArmRig& rig)
    : bus_(bus), motor_(motor), rig_(rig) {}

SimMotorServerStats SocketCanSimMotor::run(const SimMotorServerOptions& o, const volatile std::sig_atomic_t* stop) {
  if (o.step_ns <= 0 || o.max_catch_up_steps < 1 || !(o.seconds >= 0.0))
    throw Error("sim-motor: invalid server options");
  SimMotorServerStats st;
  const double dt_s = static_cast<double>(o.step_ns) * 1e-9;
  const std::int64_t t0 = monotonicClockNs();
  const std::int64_t end = o.seconds > 0.0 ? t0 + static_cast<std::int64_t>(o.seconds * 1e9) : 0;
  std::int64_t next_step = t0 + o.step_ns;
  auto usSince = [t0](std::int64_t t) { return static_cast<std::uint64_t>((t - t0) / 1000); };
  motor_.sense(rig_.q(), rig_.qd());
  pollfd pfd{bus_.fd(), POLLIN, 0};

  std::int64_t now = t0;
  bool readable = true;
  while (!(stop && *stop)) {
    // Frames first, before even reading the clock: a reply must leave as soon as its
    // command arrived (under UML every system call costs about 0.1 ms). One frame per
    // wake-up (poll reports the next at once); stamped with the last clock read, at most
    // one physics step old.
    CanFrame f, reply;
    if (readable && bus_.receive(f)) {
      if (motor_.onFrame(usSince(now), f, reply) && bus_.send(reply) != CanSendResult::kOk) ++st.send_failures;
    }
    readable = false;
    now = monotonicClockNs();
    if (end != 0 && now >= end) break;
    if (now >= next_step) {
      std::int64_t due = (now - next_step) / o.step_ns + 1;
      if (due > o.max_catch_up_steps) {
        ++st.overruns;
        next_step = now;
        due = 1;
      }
      for (std::int64_t i = 0; i < due; ++i) {
        const double tau = motor_.update(usSince(next_step), rig_.q(), rig_.qd(), dt_s);
        rig_.step(tau, dt_s);
        next_step += o.step_ns;
        ++st.steps;
      }
      st.late_steps += static_cast<std::uint64_t>(due - 1);
      motor_.sense(rig_.q(), rig_.qd());
      continue;
    }
    const std::int64_t wait = next_step - now;
    timespec ts{static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
    const int r = ppoll(&pfd, 1, &ts, nullptr);
    if (r < 0 && errno != EINTR) throw Error("sim-motor: poll on the CAN socket failed");
    readable = r > 0 && (pfd.revents & POLLIN);
  }
  st.elapsed_s = static_cast<double>(monotonicClockNs() - t0) * 1e-9;
  st.frames_received = motor_.framesReceived();
  st.replies_sent = motor_.repliesSent();
  st.watchdog_trips = motor_.watchdogTrips();
  st.commands_ignored = motor_.commandsIgnored();
  st.final_q_rad = rig_.q();
  st.final_motor_position_rad = motor_.position();
  return st;
}

}  // namespace locoman::hil
