#include "sim/sim_motor.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/can/virtual_can_bus.hpp"
#include "locoman/core/error.hpp"

namespace locoman::sim {

SimMotor::SimMotor(const MotorModel& model) : model_(model) {
  mit::validateActuator(model_.actuator);
  s_.temperature_c = model_.physics.ambient_c;
}

std::uint8_t SimMotor::errorCode() const {
  if (s_.faults.forced_error != 0) return s_.faults.forced_error;
  if (temperature() > model_.physics.over_temperature_c)
    return static_cast<std::uint8_t>(mit::MotorError::kOverTemperature);
  return 0;
}

void SimMotor::sense(double q_joint_rad, double qd_joint_radps) {
  s_.q_joint_rad = q_joint_rad;
  s_.qd_joint_radps = qd_joint_radps;
}

CanFrame SimMotor::makeReply() const {
  mit::MotorReply r;
  r.motor_id = model_.actuator.can_id;
  r.p_rad = position();
  r.v_radps = s_.qd_joint_radps;
  r.t_nm = s_.tau_nm;
  r.temperature_c = temperature();
  r.error_code = errorCode();
  r.bus_voltage_v = model_.physics.bus_voltage_v;
  return mit::packReply(model_.actuator, r, model_.firmware.reply_format);
}

bool SimMotor::onFrame(std::uint64_t now_us, const CanFrame& f, CanFrame& reply) {
  if (s_.faults.deaf) return false;
  if (f.error || f.rtr || f.extended || f.id != static_cast<std::uint32_t>(model_.actuator.can_id)) return false;
  ++s_.frames_received;
  mit::SpecialFrame kind;
  if (mit::isSpecialFrame(f, kind)) {
    switch (kind) {
      case mit::SpecialFrame::kEnterMotorMode:
        s_.motor_mode = true;
        s_.limp = false;
        s_.command = mit::MotorCommand{};
        s_.last_command_us = now_us;  // entering counts as fresh: the watchdog starts now
        break;
      case mit::SpecialFrame::kExitMotorMode:
        s_.motor_mode = false;
        s_.limp = true;
        s_.command = mit::MotorCommand{};
        break;
      case mit::SpecialFrame::kSetZero:
        if (!(s_.motor_mode && model_.firmware.zero_only_outside_motor_mode)) {
          s_.zero_offset_rad = s_.q_joint_rad;
          ++s_.zeroings;
          s_.silent_window = true;
          s_.silent_until_us = now_us + static_cast<std::uint64_t>(model_.firmware.zero_silent_ms) * 1000u;
        }
        break;
    }
  } else {
    mit::MotorCommand c;
    if (!mit::unpackCommand(model_.actuator, f, c)) return false;  // wrong DLC: firmware drops it
    if (s_.motor_mode) {
      s_.command = c;
      s_.last_command_us = now_us;
      s_.limp = false;
    } else {
      ++s_.commands_ignored;
    }
  }
  if (s_.silent_window && now_us < s_.silent_until_us) return false;
  s_.silent_window = false;
  if (s_.faults.silent) return false;
  reply = makeReply();
  ++s_.replies_sent;
  return true;
}

double SimMotor::update(std::uint64_t now_us, double q_joint_rad, double qd_joint_radps, double dt_s) {
  sense(q_joint_rad, qd_joint_radps);
  const std::uint64_t watchdog_us = static_cast<std::uint64_t>(model_.firmware.watchdog_ms) * 1000u;
  if (s_.motor_mode && !s_.limp && now_us > s_.last_command_us + watchdog_us) {
    s_.limp = true;
    s_.command = mit::MotorCommand{};
    ++s_.watchdog_trips;
  }
  double tau = 0.0;
  if (s_.motor_mode && !s_.limp && errorCode() == 0) {
    const double p = position();
    tau = s_.command.kp_nm_per_rad * (s_.command.p_des_rad - p) + s_.command.kd_nms_per_rad * (s_.command.v_des_radps - s_.qd_joint_radps) +
          s_.command.t_ff_nm;
    tau = std::clamp(tau, -model_.physics.peak_torque_nm, model_.physics.peak_torque_nm);
  }
  s_.tau_nm = tau;
  const MotorPhysicsConfig& ph = model_.physics;
  s_.temperature_c += dt_s * (ph.heating_c_per_nm2s * tau * tau - (s_.temperature_c - ph.ambient_c) / ph.cooling_time_constant_s);
  // Gearbox friction acts on the joint whether or not the motor is powered.
  return tau - ph.viscous_friction_nms * s_.qd_joint_radps;
}

SimMotor::State SimMotor::saveState() const { return s_; }

void SimMotor::restoreState(const State& s) {
  const mit::MotorCommand& c = s.command;
  for (double v : {s.q_joint_rad, s.qd_joint_radps, s.zero_offset_rad, s.temperature_c, s.tau_nm,
                   s.faults.forced_temperature_c, c.p_des_rad, c.v_des_radps, c.kp_nm_per_rad, c.kd_nms_per_rad,
                   c.t_ff_nm})
    if (!std::isfinite(v)) throw Error("SimMotor::restoreState: non-finite value in the state");
  s_ = s;
}

std::uint64_t hashState(const SimMotor::State& s) {
  std::uint64_t h = kFnvOffsetBasis;
  const auto u64 = [&h](std::uint64_t v) { fnv1a64(h, &v, sizeof v); };
  const auto f64 = [&h](double v) { fnv1a64(h, &v, sizeof v); };
  const auto flag = [&u64](bool v) { u64(v ? 1 : 0); };
  u64(s.faults.forced_error);
  flag(s.faults.force_temperature);
  f64(s.faults.forced_temperature_c);
  flag(s.faults.silent);
  flag(s.faults.deaf);
  flag(s.motor_mode);
  flag(s.limp);
  for (double v : {s.command.p_des_rad, s.command.v_des_radps, s.command.kp_nm_per_rad, s.command.kd_nms_per_rad,
                   s.command.t_ff_nm})
    f64(v);
  u64(s.last_command_us);
  u64(s.silent_until_us);
  flag(s.silent_window);
  for (double v : {s.q_joint_rad, s.qd_joint_radps, s.zero_offset_rad, s.temperature_c, s.tau_nm}) f64(v);
  for (std::uint64_t v : {s.frames_received, s.replies_sent, s.commands_ignored, s.watchdog_trips, s.zeroings}) u64(v);
  return h;
}

}  // namespace locoman::sim
