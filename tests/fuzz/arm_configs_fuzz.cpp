// The arm's configuration loaders: driver, motor model, trajectory.
#include "fuzz_support.hpp"
#include "locoman/arm/arm_driver.hpp"
#include "locoman/arm/arm_trajectory.hpp"
#include "locoman/arm/motor_model.hpp"

LOCOMAN_FUZZ_TEXT(text) {
  try { locoman::loadArmDriverConfigFromString(text, "fuzz.yaml"); } catch (const locoman::Error&) {}
  try {
    const locoman::MotorModel m = locoman::loadMotorModelFromString(text, "fuzz.yaml");
    locoman::mit::validateActuator(m.actuator);
  } catch (const locoman::Error&) {}
  locoman::loadArmTrajectoryFromString(text, "fuzz.yaml", -3.0, 3.0);
}
