#include "sensor_selection.hpp"

#include "locoman/core/error.hpp"
#include "locoman/replay/controller_setup.hpp"

namespace locoman::cli {

SensorSelection selectSensors(const std::string& name, const std::vector<ConfigOverride>& all, int default_seed) {
  SensorSelection s;
  s.name = name;
  long long seed = default_seed;
  for (const ConfigOverride& o : overridesUnder(all, "sensors"))
    if (o.path == "profile") s.name = o.value;  // --set sensors.profile=NAME, as --sensors NAME
  s.path = sim::sensorProfilePath(s.name);
  for (const ConfigOverride& o : overridesUnder(all, "sensors")) {
    if (o.path == "profile") continue;
    if (o.path != "seed") {
      s.overrides.push_back(o);
      continue;
    }
    std::size_t used = 0;
    try {
      seed = std::stoll(o.value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != o.value.size() || seed < 0 || seed > 2147483647)
      throw Error("--set sensors.seed=" + o.value + ": expected an integer in [0, 2147483647]");
  }
  s.sensors.profile = sim::loadSensorProfile(s.path, s.overrides);
  s.sensors.seed = static_cast<std::uint64_t>(seed);
  return s;
}

void recordEstimation(replay::LogHeader& header, const std::string& path, const std::vector<ConfigOverride>& overrides,
                      double start_x_m, double start_y_m) {
  replay::recordEstimation(header, path, overrides, start_x_m, start_y_m);  // as the controller setup records it
}

void recordSensors(replay::LogHeader& header, const SensorSelection& s) {
  header.addFile("sensors", s.path, s.overrides);
  header.setParam("sensors", s.name);
  header.setParam("sensor_seed", std::to_string(s.sensors.seed));
}

}  // namespace locoman::cli
