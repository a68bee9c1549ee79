#include "hil/socketcan_arm_plant.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/arm/mit_protocol.hpp"
#include "locoman/core/error.hpp"

namespace locoman::hil {

SocketCanArmPlant::SocketCanArmPlant(SocketCanBus& bus, const ActuatorConfig& actuator,
                                     const SocketCanArmPlantOptions& options)
    : actuator_(actuator), options_(options), backend_(bus, options.backend) {
  if (!(options_.follow_kp_nm_per_rad > 0.0) || !(options_.follow_kd_nms_per_rad >= 0.0) ||
      !std::isfinite(options_.follow_kp_nm_per_rad) || !std::isfinite(options_.follow_kd_nms_per_rad))
    throw Error("socketcan arm plant: follow gains must be finite, kp > 0, kd >= 0");
  motor_p_rad_ = options_.start_q_rad;
}

void SocketCanArmPlant::absorb(std::uint64_t tick) {
  backend_.read(tick, in_scratch_);
  for (const CanFrame& f : in_scratch_.can_rx) {
    mit::ReplyFormat format;
    mit::MotorReply reply;
    if (!f.error && mit::replyFormatFromDlc(f.dlc, format) &&
        mit::decodeReply(actuator_, f, format, reply) == mit::DecodeStatus::kOk) {
      motor_p_rad_ = reply.p_rad;
      motor_v_radps_ = reply.v_radps;
      have_reply_ = true;
      ++replies_decoded_;
    }
    if (!pending_.push_back(f)) ++rx_overflow_;
  }
}

void SocketCanArmPlant::onControllerFrames(std::uint64_t tick, const CanFrameList& tx) {
  out_scratch_.can_tx = tx;
  backend_.write(out_scratch_);  // sends, then waits for the reply
  absorb(tick);                  // so the joint follows this tick's reply
}

double SocketCanArmPlant::jointTorque(std::uint64_t, double q_rad, double qd_radps) {
  const double v = have_reply_ ? motor_v_radps_ : 0.0;
  const double tau =
      options_.follow_kp_nm_per_rad * (motor_p_rad_ - q_rad) + options_.follow_kd_nms_per_rad * (v - qd_radps);
  const double lim = actuator_.torque_limit_nm;
  return std::clamp(tau, -lim, lim);
}

void SocketCanArmPlant::collectReplies(std::uint64_t tick, CanFrameList& rx) {
  absorb(tick);  // late replies join in arrival order
  for (const CanFrame& f : pending_)
    if (!rx.push_back(f)) ++rx_overflow_;
  pending_.clear();
}

}  // namespace locoman::hil
