#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "sim/stand_scenario.hpp"

namespace locoman::cli {

int standCommand(int argc, char** argv) {
  Args args("stand", "Stand the simulated robot up from a crouch with a joint PD controller and hold it; the arm is\n"
            "held over CAN. Writes DIR/summary.json, DIR/timeseries.csv and DIR/can.log (candump format).",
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
  const RunReport report = sim::runStandScenario(o);
  report.write(out);
  std::cout << report.summaryJson();
  return report.ok() ? kExitOk : kExitRunFailed;
}

}  // namespace locoman::cli
