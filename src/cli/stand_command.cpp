#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/core/error.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "run_log_support.hpp"
#include "sensor_selection.hpp"
#include "sim/stand_scenario.hpp"

namespace locoman::cli {

int standCommand(int argc, char** argv) {
  Args args("stand", "Stand the simulated robot up from a crouch with a joint PD controller and hold it; the arm is\n"
            "held over CAN. Writes DIR/summary.json, DIR/timeseries.csv, DIR/can.log (candump format),\n"
            "DIR/run.lmlog (the run log: `locoman replay DIR/run.lmlog`) and DIR/view.json (for `locoman view DIR`).",
            simulationOptions({{"seconds", "S", "simulated time", "10"},
                               {"stand-config", "FILE", "stand controller configuration",
                                "config/controller/stand.yaml"}}));
  if (!args.parse(argc, argv)) return 0;
  sim::StandScenarioOptions o;
  o.files.robot = args.get("robot");
  o.files.world = args.get("world");
  o.stand_config = args.get("stand-config");
  o.seconds = args.getDuration("seconds").seconds;
  const std::vector<ConfigOverride> overrides = parseConfigOverrides(args.getAll("set"));
  for (const ConfigOverride& x : overrides)
    if (x.path.rfind("sensors.", 0) != 0 && x.path.rfind("estimation.", 0) != 0)
      throw Error(x.text() + ": stand takes only sensors.* and estimation.* overrides");
  o.estimation_overrides = overridesUnder(overrides, "estimation");
  const std::string estimation_file = sim::ScenarioDescription{}.estimation_file;
  const SensorSelection sensors = selectSensors(args.get("sensors"), overrides, 1);
  o.sensors = sensors.sensors;
  o.add_to_header = [&](replay::LogHeader& h) {
    recordSensors(h, sensors);
    recordEstimation(h, estimation_file, o.estimation_overrides, 0.0, 0.0);
  };
  // The output folder (runtime/output_dir.hpp) is opened once the scenario has read and
  // validated every input; none of its files may be one of them.
  std::unique_ptr<OutputDir> out;
  o.open_outputs = [&](const sim::Scenario& s) {
    const std::string motor = motorModelPath(s.description().files.motor_dir, s.model().config().arm.actuator.model);
    out = std::make_unique<OutputDir>(args.get("out"), simulationOutputs(),
                                      std::vector<std::string>{o.files.robot, o.files.world, o.files.arm_driver,
                                                               o.stand_config, motor, sensors.path,
                                                               estimation_file});
    return sim::StandOutputPaths{out->partialPath("can.log"), out->partialPath("view.json"),
                                 out->partialPath("run.lmlog")};
  };
  o.command_line = commandLine("stand", argc, argv);
  installStopSignals();
  o.stop_flag = stopFlag();
  RunReport report = sim::runStandScenario(o);
  if (!stopSignalName().empty()) {
    char b[160];
    std::snprintf(b, sizeof b, "stopped by signal %s at t=%.3f s", stopSignalName().c_str(),
                  static_cast<double>(report.ticks()) * report.tickSeconds());
    report.setStatus("stopped", b);
  }
  report.write(*out);
  std::cout << report.summaryJson();
  return report.ok() ? kExitOk : kExitRunFailed;
}

}  // namespace locoman::cli
