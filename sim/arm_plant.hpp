#pragma once
/// @file
/// The seam between the controller's CAN traffic and the simulated arm joint.
/// Each 1 ms step the sim backend hands the ArmPlant the frames the controller
/// sent, asks it for the torque on the arm joint, and collects its reply
/// frames for the next CycleInput. The CAN motor model implements it (see
/// sim/sim_motor.hpp); HeldArmPlant is a CAN-free fixture.

#include <cstdint>

#include "locoman/runtime/cycle_records.hpp"
#include "locoman/config/world_config.hpp"

namespace locoman::sim {

class ArmPlant {
 public:
  virtual ~ArmPlant() = default;
  /// Frames the controller sent during `tick`, in order.
  virtual void onControllerFrames(std::uint64_t tick, const CanFrameList& tx) = 0;
  /// Torque to apply to the arm joint for the 1 ms step after `tick`, given
  /// the joint's measured angle and rate (q = 0 forward, q > 0 lowers the gripper).
  virtual double jointTorque(std::uint64_t tick, double q_rad, double qd_radps) = 0;
  /// Appends the frames the controller will receive in the input of `tick`.
  virtual void collectReplies(std::uint64_t tick, CanFrameList& rx) = 0;
};

/// No CAN at all: holds the arm joint with a PD at a fixed angle,
/// tau = kp (q_hold - q) - kd qd, saturated at the actuator's torque limit.
/// For tests and scenarios that do not involve the arm.
class HeldArmPlant final : public ArmPlant {
 public:
  /// `torque_limit_nm` > 0 (normally RobotConfig::arm.actuator.torque_limit_nm).
  HeldArmPlant(const HeldArmConfig& config, double torque_limit_nm);

  void onControllerFrames(std::uint64_t tick, const CanFrameList& tx) override;
  double jointTorque(std::uint64_t tick, double q_rad, double qd_radps) override;
  void collectReplies(std::uint64_t tick, CanFrameList& rx) override;

  /// Changes the held angle (e.g. between test phases).
  void setHoldAngle(double q_rad) { config_.q_rad = q_rad; }
  const HeldArmConfig& config() const { return config_; }

 private:
  HeldArmConfig config_;
  double torque_limit_nm_;
};

}  // namespace locoman::sim
