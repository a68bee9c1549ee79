#pragma once
// `locoman replay LOG --sim [--set PATH=VALUE ...] [--out DIR]`: the closed-loop what-if.
//
// The simulator's state is not in the run log, but the simulation is deterministic: the run is
// rebuilt from the log's header and run again from tick 0, in the simulator, with the change. The
// header's command line (the run command, its mission and options, its --set overrides, the sensor
// profile and seed) is run again in this process with --out DIR and the new --set values added
// (--realtime dropped; a run on a real CAN bus is refused). The rebuilt run's header must then be
// the recorded one with the change applied, role by role (every config text, the parameters): a
// config file edited on disk since the run is reported and the what-if fails (exit 1), so a
// "no difference" is never the product of other inputs. The new run log is then compared with the
// recording (replay::diffLogs, as `locoman diff`): the first cycle and the fields that differ.
// From a later snapshot would need the world's state, which the log does not hold: --from is
// refused with --sim.

#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"
#include "locoman/replay/run_log_reader.hpp"

namespace locoman::cli {

/// Runs the closed-loop what-if; prints the run's own output, then the comparison. Exit 0: the
/// new run ran and was compared (identical or not: the report says); 1: it could not be
/// compared (the rebuilt header differs, the run failed to start); 2: bad input.
int simWhatIf(const replay::RunLogReader& log, const std::string& log_path, const std::vector<ConfigOverride>& overrides,
              const std::string& out_dir);

}  // namespace locoman::cli
