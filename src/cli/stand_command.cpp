#include <cstdio>
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "run_log_support.hpp"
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
  OutputDir out(args.get("out"), simulationOutputs());
  o.can_log_path = out.partialPath("can.log");
  o.view_path = out.partialPath("view.json");
  o.run_log_path = out.partialPath("run.lmlog");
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
  report.write(out);
  std::cout << report.summaryJson();
  return report.ok() ? kExitOk : kExitRunFailed;
}

}  // namespace locoman::cli
