#pragma once
/// @file
/// Serves the simulated motor on a real CAN interface (`locoman sim-motor`):
/// frames from the bus go to SimMotor, which answers at once; every 1 ms of
/// the monotonic clock the arm rig (ODE) advances one step under the motor's
/// torque. Single-threaded: ppoll() on the socket until the next physics
/// step, so a reply leaves within microseconds of its command.

#include <csignal>
#include <cstdint>

#include "locoman/can/socketcan_bus.hpp"
#include "sim/arm_rig.hpp"
#include "sim/sim_motor.hpp"

namespace locoman::hil {

struct SimMotorServerOptions {
  double seconds = 0.0;               ///< 0: until *stop becomes non-zero
  std::int64_t step_ns = 1'000'000;   ///< physics step (1 kHz)
  int max_catch_up_steps = 50;        ///< further behind than this: re-anchor (counted as an overrun)
};

struct SimMotorServerStats {
  std::uint64_t steps = 0;            ///< physics steps taken
  std::uint64_t late_steps = 0;       ///< steps taken to catch up after a late wake-up
  std::uint64_t overruns = 0;         ///< re-anchored after falling too far behind
  std::uint64_t frames_received = 0;  ///< frames for this motor
  std::uint64_t replies_sent = 0;
  std::uint64_t send_failures = 0;    ///< replies the bus refused
  std::uint64_t watchdog_trips = 0;
  std::uint64_t commands_ignored = 0;
  double elapsed_s = 0.0;
  double final_q_rad = 0.0;           ///< rig angle at the end
  double final_motor_position_rad = 0.0;
};

class SocketCanSimMotor {
 public:
  /// None is owned; all must outlive the server.
  SocketCanSimMotor(SocketCanBus& bus, sim::SimMotor& motor, sim::ArmRig& rig);
  /// Runs until options.seconds have passed or *stop != 0 (may be null).
  SimMotorServerStats run(const SimMotorServerOptions& options, const volatile std::sig_atomic_t* stop);

 private:
  SocketCanBus& bus_;
  sim::SimMotor& motor_;
  sim::ArmRig& rig_;
};

}  // namespace locoman::hil
