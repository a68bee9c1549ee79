#pragma once
// The simulator's sensor models a run command uses (run, walk, stand):
// `--sensors NAME` (config/sensors/NAME.yaml, or a path), `--set sensors.KEY=VALUE`
// overrides of the profile, `--set sensors.seed=N` the seed of its random
// streams (`--set sensors.profile=NAME` is --sensors NAME). Recorded in the run log's header (the profile text after the
// overrides, the seed), though replay needs neither: the readings are logged.

#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "sim/scenario.hpp"

namespace locoman::cli {

struct SensorSelection {
  std::string name;                       ///< as given (profile name or path)
  std::string path;                       ///< the profile file
  std::vector<ConfigOverride> overrides;  ///< sensors.* (prefix removed), without seed
  sim::PlantSensors sensors;
};

/// `all_overrides`: every --set; those under "sensors." are used here. Throws Error (bad input).
SensorSelection selectSensors(const std::string& name, const std::vector<ConfigOverride>& all_overrides,
                              int default_seed);
/// Header file "sensors" and params "sensors" (the name) and "sensor_seed".
void recordSensors(replay::LogHeader& header, const SensorSelection& s);

/// The controller's state estimator file (with `--set estimation.*`) and the start position it
/// is told: header file "estimation", param "estimation_start_m" ("x y"), as replay rebuilds it.
void recordEstimation(replay::LogHeader& header, const std::string& path, const std::vector<ConfigOverride>& overrides,
                      double start_x_m, double start_y_m);

}  // namespace locoman::cli
