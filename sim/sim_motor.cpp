#include "sim/sim_motor.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/can/virtual_can_bus.hpp"
#include "locoman/core/error.hpp"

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

SimMotor::State SimMotor::saveState() const {
  State s;
  s.faults = faults_;
  s.motor_mode = motor_mode_;
  s.limp = limp_;
  s.command = cmd_;
  s.last_command_us = last_command_us_;
  s.silent_until_us = silent_until_us_;
  s.silent_window = silent_window_;
  s.q_joint_rad = q_joint_rad_;
  s.qd_joint_radps = qd_joint_radps_;
  s.zero_offset_rad = zero_offset_rad_;
  s.temperature_c = temperature_c_;
  s.tau_nm = tau_nm_;
  s.frames_received = frames_received_;
  s.replies_sent = replies_sent_;
  s.commands_ignored = commands_ignored_;
  s.watchdog_trips = watchdog_trips_;
  s.zeroings = zeroings_;
  return s;
}

void SimMotor::restoreState(const State& s) {
  const mit::MotorCommand& c = s.command;
  for (double v : {s.q_joint_rad, s.qd_joint_radps, s.zero_offset_rad, s.temperature_c, s.tau_nm,
                   s.faults.forced_temperature_c, c.p_des_rad, c.v_des_radps, c.kp_nm_per_rad, c.kd_nms_per_rad,
                   c.t_ff_nm})
    if (!std::isfinite(v)) throw Error("SimMotor::restoreState: non-finite value in the state");
  faults_ = s.faults;
  motor_mode_ = s.motor_mode;
  limp_ = s.limp;
  cmd_ = s.command;
  last_command_us_ = s.last_command_us;
  silent_until_us_ = s.silent_until_us;
  silent_window_ = s.silent_window;
  q_joint_rad_ = s.q_joint_rad;
  qd_joint_radps_ = s.qd_joint_radps;
  zero_offset_rad_ = s.zero_offset_rad;
  temperature_c_ = s.temperature_c;
  tau_nm_ = s.tau_nm;
  frames_received_ = s.frames_received;
  replies_sent_ = s.replies_sent;
  commands_ignored_ = s.commands_ignored;
  watchdog_trips_ = s.watchdog_trips;
  zeroings_ = s.zeroings;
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
