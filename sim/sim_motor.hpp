#pragma once
/// @file
/// The simulated MIT-protocol motor: the firmware side of the arm's CAN link.
/// It decodes command frames, applies
///   tau = kp (p_des - p) + kd (v_des - v) + t_ff, saturated at the peak torque,
/// to the joint it drives and answers every frame it receives with its encoded
/// state, temperature and error byte. Firmware behaviour modelled:
///   - commands are ignored outside motor mode (FC enters, FD leaves; both reset the command);
///   - watchdog: no command for watchdog_ms in motor mode -> the command is
///     zeroed and the motor goes limp (zero torque, no braking);
///   - set zero (FE): the current position becomes zero (ignored in motor mode
///     if the firmware says so); no replies for zero_silent_ms afterwards;
///   - any non-zero error code makes the output torque zero;
///   - a first-order thermal model; above over_temperature_c error code 1.
/// Injectable faults: forced error byte, forced temperature, silent (receives
/// and acts, but sends nothing), deaf (ignores every frame).
///
/// Time is passed in by the caller as microseconds, so the same code runs
/// deterministically in the simulator (tick * 1000) and in real time
/// (monotonic clock) in `locoman sim-motor`.

#include <cstdint>

#include "locoman/arm/mit_protocol.hpp"
#include "locoman/arm/motor_model.hpp"

namespace locoman::sim {

struct SimMotorFaults {
  std::uint8_t forced_error = 0;       ///< non-zero: reported in every reply (and limp)
  bool force_temperature = false;
  double forced_temperature_c = 0.0;   ///< with force_temperature: the winding temperature
  bool silent = false;                 ///< acts on frames but never replies
  bool deaf = false;                   ///< ignores every frame (as if unplugged)
};

class SimMotor {
 public:
  /// Uses model.actuator for ranges and ids; throws Error if they are invalid.
  explicit SimMotor(const MotorModel& model);

  /// Handles one received frame at time `now_us`. Returns true if the motor
  /// answers it; then `reply` holds the reply frame.
  bool onFrame(std::uint64_t now_us, const CanFrame& frame, CanFrame& reply);

  /// Updates the sensed joint state (output side, radians, before the zero
  /// offset), advances the watchdog and thermal model by `dt_s`, and returns the
  /// torque the motor applies over the next step (positive = +q direction).
  double update(std::uint64_t now_us, double q_joint_rad, double qd_joint_radps, double dt_s);

  /// Sets the sensed joint state without advancing time (e.g. before the first frame).
  void sense(double q_joint_rad, double qd_joint_radps);

  void setFaults(const SimMotorFaults& faults) { s_.faults = faults; }
  const SimMotorFaults& faults() const { return s_.faults; }

  bool motorMode() const { return s_.motor_mode; }
  bool limp() const { return s_.limp; }
  /// Motor position as reported (joint angle minus the zero offset).
  double position() const { return s_.q_joint_rad - s_.zero_offset_rad; }
  double zeroOffset() const { return s_.zero_offset_rad; }
  double temperature() const { return s_.faults.force_temperature ? s_.faults.forced_temperature_c : s_.temperature_c; }
  std::uint8_t errorCode() const;
  double lastTorque() const { return s_.tau_nm; }
  const mit::MotorCommand& command() const { return s_.command; }
  const MotorModel& model() const { return model_; }

  std::uint64_t framesReceived() const { return s_.frames_received; }
  std::uint64_t repliesSent() const { return s_.replies_sent; }
  std::uint64_t commandsIgnored() const { return s_.commands_ignored; }  ///< outside motor mode
  std::uint64_t watchdogTrips() const { return s_.watchdog_trips; }
  std::uint64_t zeroings() const { return s_.zeroings; }

  /// Everything that changes while the motor runs (the model is configuration).
  struct State {
    SimMotorFaults faults;
    bool motor_mode = false;
    bool limp = true;
    mit::MotorCommand command;
    std::uint64_t last_command_us = 0;
    std::uint64_t silent_until_us = 0;
    bool silent_window = false;
    double q_joint_rad = 0.0;
    double qd_joint_radps = 0.0;
    double zero_offset_rad = 0.0;
    double temperature_c = 0.0;
    double tau_nm = 0.0;
    std::uint64_t frames_received = 0, replies_sent = 0, commands_ignored = 0, watchdog_trips = 0, zeroings = 0;
  };
  State saveState() const;
  /// Reinstates a saved state; afterwards the motor behaves exactly as the
  /// saved one did (given the same model). Non-finite values are an Error.
  void restoreState(const State& state);

 private:
  CanFrame makeReply() const;

  MotorModel model_;
  State s_;  ///< all mutable state, so saveState / restoreState cannot miss a field
};

/// FNV-1a 64 over every field of `state`.
std::uint64_t hashState(const SimMotor::State& state);

}  // namespace locoman::sim
