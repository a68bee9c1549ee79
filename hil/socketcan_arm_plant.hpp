#pragma once
/// @file
/// The simulated robot's arm joint driven by a motor on a real SocketCAN
/// interface (a real motor on can0, or `locoman sim-motor` on vcan0): the
/// hardware-in-the-loop arm of `locoman run --arm-bus socketcan:IFACE`.
///
/// Per 1 ms simulator tick t (sim::ArmPlant):
///  - onControllerFrames(t, tx): the controller's frames go onto the bus and
///    the plant waits (at most reply_wait_ns) for the motor's reply
///    (SocketCanArmBackend: the same send / wait / receive / candump log as
///    the arm bench);
///  - jointTorque(t, q, qd): the ODE arm joint follows the motor's last
///    reported state, tau = kp (p_motor - q) + kd (v_motor - qd), saturated at
///    the actuator's torque limit: the motor is the truth, the simulated link
///    (with the held object) follows it;
///  - collectReplies(t + 1, rx): the frames that arrived, in arrival order,
///    form the next CycleInput's can_rx (logged inputs: the run replays bit
///    for bit although the bus timing is not repeatable).
/// Before the first decoded reply the joint is held at its start angle.

#include <cstdint>

#include "hil/socketcan_arm_backend.hpp"
#include "locoman/config/robot_config.hpp"
#include "sim/arm_plant.hpp"

namespace locoman::hil {

struct SocketCanArmPlantOptions {
  SocketCanArmBackendOptions backend;   ///< reply id, reply wait, candump log
  double follow_kp_nm_per_rad = 400.0;  ///< coupling of the simulated joint to the motor's reported angle
  double follow_kd_nms_per_rad = 8.0;
  double start_q_rad = 0.0;             ///< held until the first reply
};

class SocketCanArmPlant final : public sim::ArmPlant {
 public:
  /// `bus` is not owned. `actuator` decodes the replies (ids, ranges) and
  /// gives the torque limit. Throws Error on a bad option.
  SocketCanArmPlant(SocketCanBus& bus, const ActuatorConfig& actuator, const SocketCanArmPlantOptions& options);

  void onControllerFrames(std::uint64_t tick, const CanFrameList& tx) override;
  double jointTorque(std::uint64_t tick, double q_rad, double qd_radps) override;
  void collectReplies(std::uint64_t tick, CanFrameList& rx) override;

  SocketCanArmBackend& backend() { return backend_; }
  /// Replies decoded so far (the motor's state the joint follows).
  std::uint64_t repliesDecoded() const { return replies_decoded_; }
  double motorPositionRad() const { return motor_p_rad_; }
  /// Frames dropped because a cycle's frame list was full.
  std::uint64_t rxOverflow() const { return rx_overflow_; }

 private:
  void absorb(std::uint64_t tick);  ///< receives, decodes the motor's state, queues for rx

  ActuatorConfig actuator_;
  SocketCanArmPlantOptions options_;
  SocketCanArmBackend backend_;
  CycleOutput out_scratch_;  ///< carries tx into the backend (no per-tick allocation)
  CycleInput in_scratch_;    ///< carries rx out of it
  CanFrameList pending_;     ///< received, not yet handed to the controller
  std::uint64_t rx_overflow_ = 0;
  bool have_reply_ = false;
  double motor_p_rad_ = 0.0;
  double motor_v_radps_ = 0.0;
  std::uint64_t replies_decoded_ = 0;
};

}  // namespace locoman::hil
