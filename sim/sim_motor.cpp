#include "sim/sim_motor.hpp"

#include <algorithm>
#include <cmath>

namespace locoman::sim {

SimMotor::SimMotor(const MotorModel& model) : model_(model) {
  mit::validateActuator(model_.actuator);
  temperature_c_ = model_.physics.ambient_c;
}

std::uint8_t SimMotor::errorCode() const {
  if (faults_.forced_error != 0) return faults_.forced_error;
  if (temperature() > model_.physics.over_temperature_c)
    return static_cast<std::uint8_t>(mit::MotorError::kOverTemperature);
  return 0;
}

void SimMotor::sense(double q_joint_rad, double qd_joint_radps) {
  q_joint_rad_ = q_joint_rad;
  qd_joint_radps_ = qd_joint_radps;
}

CanFrame SimMotor::makeReply() const {
  mit::MotorReply r;
  r.motor_id = model_.actuator.can_id;
  r.p_rad = position();
  r.v_radps = qd_joint_radps_;
  r.t_nm = tau_nm_;
  r.temperature_c = temperature();
  r.error_code = errorCode();
  r.bus_voltage_v = model_.physics.bus_voltage_v;
  return mit::packReply(model_.actuator, r, model_.firmware.reply_format);
}

bool SimMotor::onFrame(std::uint64_t now_us, const CanFrame& f, CanFrame& reply) {
  if (faults_.deaf) return false;
  if (f.error || f.rtr || f.extended || f.id != static_cast<std::uint32_t>(model_.actuator.can_id)) return false;
  ++frames_received_;
  mit::SpecialFrame kind;
  if (mit::isSpecialFrame(f, kind)) {
    switch (kind) {
      case mit::SpecialFrame::kEnterMotorMode:
        motor_mode_ = true;
        limp_ = false;
        cmd_ = mit::MotorCommand{};
        last_command_us_ = now_us;  // entering counts as fresh: the watchdog starts now
        break;
      case mit::SpecialFrame::kExitMotorMode:
        motor_mode_ = false;
        limp_ = true;
        cmd_ = mit::MotorCommand{};
        break;
      case mit::SpecialFrame::kSetZero:
        if (!(motor_mode_ && model_.firmware.zero_only_outside_motor_mode)) {
          zero_offset_rad_ = q_joint_rad_;
          ++zeroings_;
          silent_window_ = true;
          silent_until_us_ = now_us + static_cast<std::uint64_t>(model_.firmware.zero_silent_ms) * 1000u;
        }
        break;
    }
  } else {
    mit::MotorCommand c;
    if (!mit::unpackCommand(model_.actuator, f, c)) return false;  // wrong DLC: firmware drops it
    if (motor_mode_) {
      cmd_ = c;
      last_command_us_ = now_us;
      limp_ = false;
    } else {
      ++commands_ignored_;
    }
  }
  if (silent_window_ && now_us < silent_until_us_) return false;
  silent_window_ = false;
  if (faults_.silent) return false;
  reply = makeReply();
  ++replies_sent_;
  return true;
}

double SimMotor::update(std::uint64_t now_us, double q_joint_rad, double qd_joint_radps, double dt_s) {
  sense(q_joint_rad, qd_joint_radps);
  const std::uint64_t watchdog_us = static_cast<std::uint64_t>(model_.firmware.watchdog_ms) * 1000u;
  if (motor_mode_ && !limp_ && now_us > last_command_us_ + watchdog_us) {
    limp_ = true;
    cmd_ = mit::MotorCommand{};
    ++watchdog_trips_;
  }
  double tau = 0.0;
  if (motor_mode_ && !limp_ && errorCode() == 0) {
    const double p = position();
    tau = cmd_.kp_nm_per_rad * (cmd_.p_des_rad - p) + cmd_.kd_nms_per_rad * (cmd_.v_des_radps - qd_joint_radps_) +
          cmd_.t_ff_nm;
    tau = std::clamp(tau, -model_.physics.peak_torque_nm, model_.physics.peak_torque_nm);
  }
  tau_nm_ = tau;
  const MotorPhysicsConfig& ph = model_.physics;
  temperature_c_ += dt_s * (ph.heating_c_per_nm2s * tau * tau - (temperature_c_ - ph.ambient_c) / ph.cooling_time_constant_s);
  // Gearbox friction acts on the joint whether or not the motor is powered.
  return tau - ph.viscous_friction_nms * qd_joint_radps_;
}

}  // namespace locoman::sim
