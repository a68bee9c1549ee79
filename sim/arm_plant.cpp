#include "sim/arm_plant.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/core/error.hpp"

namespace locoman::sim {

HeldArmPlant::HeldArmPlant(const HeldArmConfig& config, double torque_limit_nm)
    : config_(config), torque_limit_nm_(torque_limit_nm) {
  if (!(torque_limit_nm > 0.0) || !std::isfinite(torque_limit_nm))
    throw Error("HeldArmPlant: torque limit must be a positive number");
  if (config.kp_nm_per_rad < 0.0 || config.kd_nms_per_rad < 0.0)
    throw Error("HeldArmPlant: gains must be non-negative");
}

// The held arm ignores the bus: there is no motor to talk to.
void HeldArmPlant::onControllerFrames(std::uint64_t, const CanFrameList&) {}

double HeldArmPlant::jointTorque(std::uint64_t, double q_rad, double qd_radps) {
  const double tau = config_.kp_nm_per_rad * (config_.q_rad - q_rad) - config_.kd_nms_per_rad * qd_radps;
  return std::clamp(tau, -torque_limit_nm_, torque_limit_nm_);
}

void HeldArmPlant::collectReplies(std::uint64_t, CanFrameList&) {}

}  // namespace locoman::sim
