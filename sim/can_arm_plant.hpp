#pragma once
/// @file
/// The arm joint driven through CAN: the controller's frames go onto a
/// VirtualCanBus endpoint, the simulated motor (SimMotor) answers on the other
/// endpoint, and its torque drives the ODE arm joint.
///
/// Timing per 1 ms simulator tick t (the bus runs two bus ticks per sim tick):
///   bus tick 2t      onControllerFrames(t): the controller endpoint sends tx(t);
///   bus tick 2t + 1  jointTorque(t): the motor receives tx(t), reads the joint,
///                    answers and computes the torque for this step;
///   bus tick 2t + 2  collectReplies(t + 1): the replies reach the controller's
///                    input of tick t + 1.
/// So a fault window of sim ticks [a, b) is bus ticks [2a, 2b) (busTick()).
/// A transition of the controller endpoint into bus-off is reported to the
/// controller as a SocketCAN-style error frame (CAN_ERR_FLAG, class
/// CAN_ERR_BUSOFF 0x40 in the identifier), as a real interface would.

#include <cstdint>

#include "locoman/arm/motor_model.hpp"
#include "locoman/can/virtual_can_bus.hpp"
#include "sim/arm_plant.hpp"
#include "sim/sim_motor.hpp"

namespace locoman::sim {

class CanArmPlant final : public ArmPlant {
 public:
  static constexpr std::size_t kControllerEndpoint = 0;
  static constexpr std::size_t kMotorEndpoint = 1;
  static constexpr std::uint64_t kBusTicksPerTick = 2;
  static constexpr std::uint32_t kBusOffErrorId = 0x40;  ///< CAN_ERR_BUSOFF

  /// `model` gives the motor's firmware and physics; `actuator` (normally
  /// RobotConfig::arm.actuator) its ids and ranges as flashed, so the motor
  /// and the driver agree. `dt_s` is the simulator step (0.001).
  CanArmPlant(const MotorModel& model, const ActuatorConfig& actuator, double dt_s);

  void onControllerFrames(std::uint64_t tick, const CanFrameList& tx) override;
  double jointTorque(std::uint64_t tick, double q_rad, double qd_radps) override;
  void collectReplies(std::uint64_t tick, CanFrameList& rx) override;

  /// The bus, for fault injection on either endpoint and traffic observers.
  VirtualCanBus& bus() { return bus_; }
  /// Faults of one endpoint given in 1 ms cycle ticks (a mission's `faults: arm_bus:`,
  /// docs/missions.md): windows and delays scaled to bus ticks (kBusTicksPerTick per
  /// cycle), frame counts and probabilities unchanged; then bus().setFaults().
  void setCycleFaults(std::size_t endpoint, const CanEndpointFaults& cycle_faults);
  SimMotor& motor() { return motor_; }
  const SimMotor& motor() const { return motor_; }
  /// First bus tick belonging to sim tick `tick`.
  static std::uint64_t busTick(std::uint64_t tick) { return tick * kBusTicksPerTick; }

  /// Frames the controller asked to send but the bus refused (queue full, bus-off, down).
  std::uint64_t sendFailures() const { return send_failures_; }
  /// Replies dropped because the controller's frame list was full.
  std::uint64_t rxOverflow() const { return rx_overflow_; }

  /// The plant's complete state: the bus, the motor and the plant's own
  /// bookkeeping. A restore reinstates it exactly (bus observers stay as they are).
  struct State {
    VirtualCanBus::State bus;
    SimMotor::State motor;
    bool reported_bus_off = false;
    std::uint64_t send_failures = 0;
    std::uint64_t rx_overflow = 0;
  };
  State saveState() const;
  /// Throws Error (see VirtualCanBus::restoreState, SimMotor::restoreState) on
  /// a state that does not fit this plant; the plant is then unchanged.
  void restoreState(const State& state);
  /// FNV-1a 64 over saveState() (bus, motor and counters).
  std::uint64_t stateHash() const;

 private:
  void advanceTo(std::uint64_t bus_tick);
  static MotorModel withIds(const MotorModel& model, const ActuatorConfig& actuator);

  VirtualCanBus bus_;
  SimMotor motor_;
  double dt_s_;
  bool reported_bus_off_ = false;
  std::uint64_t send_failures_ = 0;
  std::uint64_t rx_overflow_ = 0;
};

/// FNV-1a 64 over every field of `state`.
std::uint64_t hashState(const CanArmPlant::State& state);

}  // namespace locoman::sim
