#pragma once
/// @file
/// A motor model file (config/arm/motors/*.yaml): the MIT ranges of one
/// actuator type, its firmware behaviour and the few physical figures the
/// simulated motor needs. Loaded strictly (file:line:key errors).

#include <string>

#include "locoman/arm/mit_protocol.hpp"
#include "locoman/config/robot_config.hpp"

namespace locoman {

struct MotorFirmwareConfig {
  mit::ReplyFormat reply_format = mit::ReplyFormat::kFull8;  ///< reply DLC 6, 7 or 8
  int watchdog_ms = 25;               ///< no command for this long -> limp (zero torque)
  int zero_silent_ms = 1000;          ///< no replies for this long after a set-zero frame
  bool zero_only_outside_motor_mode = true;  ///< set-zero is ignored in motor mode
};

struct MotorPhysicsConfig {
  double peak_torque_nm = 0.0;        ///< output torque saturation
  double rotor_inertia_kgm2 = 0.0;    ///< reflected to the output
  double viscous_friction_nms = 0.0;  ///< output-side viscous friction
  double ambient_c = 25.0;
  double heating_c_per_nm2s = 0.0;    ///< dT/dt = heating tau^2 - (T - ambient) / tau_thermal
  double cooling_time_constant_s = 1.0;
  double over_temperature_c = 100.0;  ///< reply error code 1 above this
  double bus_voltage_v = 24.0;        ///< reported by the 7-byte reply
};

struct MotorModel {
  ActuatorConfig actuator;  ///< ranges and default ids (the `actuator:` block)
  MotorFirmwareConfig firmware;
  MotorPhysicsConfig physics;
};

/// Loads a motor model file; throws Error naming file:line:key.
MotorModel loadMotorModel(const std::string& path);
/// Same from YAML text (tests); `source_name` stands in for the file.
MotorModel loadMotorModelFromString(const std::string& text, const std::string& source_name);
/// Loads the model `name` from `dir` (motorModelPath); an unknown name is an Error
/// that lists the models the folder has.
MotorModel loadMotorModelByName(const std::string& dir, const std::string& name);
/// "AK10-9" -> "<dir>/ak10-9.yaml" (lower case); throws if the name has characters other
/// than letters, digits, '-' and '_'.
std::string motorModelPath(const std::string& dir, const std::string& model_name);

/// The arm driver expects replies of `driver_reply`; the motor's firmware
/// sends `motor.firmware.reply_format`. Throws Error naming both files and
/// keys unless they agree (the driver would count every reply as bad length).
void checkReplyLengthMatches(mit::ReplyFormat driver_reply, const std::string& driver_source, const MotorModel& motor,
                             const std::string& motor_source);

}  // namespace locoman
