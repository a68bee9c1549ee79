// The robot configuration loader (config/robot/*.yaml).
#include "fuzz_support.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/model/robot_model.hpp"

LOCOMAN_FUZZ_TEXT(text) {
  const locoman::RobotConfig c = locoman::loadRobotConfigFromString(text, "fuzz.yaml");
  locoman::RobotModel model(c);  // the model's own consistency checks
}
