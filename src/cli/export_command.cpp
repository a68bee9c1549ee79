// locoman export: a run log as CSV (every field of every cycle) or candump.

#include <iostream>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/can/candump.hpp"
#include "locoman/core/error.hpp"
#include "locoman/replay/log_export.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "run_log_support.hpp"

namespace locoman::cli {

int exportCommand(int argc, char** argv) {
  Args args("export LOG",
            "Export a run log: --csv FILE (one row per cycle, a column per input and output field) or\n"
            "--candump FILE (frames received and sent, time-stamped by tick). Replays the controller for the\n"
            "outputs the log holds only as hashes.",
            {{"csv", "FILE", "write CSV here", "", OptionKind::kText},
             {"candump", "FILE", "write a candump log here", "", OptionKind::kText},
             {"interface", "NAME", "interface name in the candump log", "can0"}});
  if (argc < 1 || std::string(argv[0]).rfind("--", 0) == 0) {
    if (argc >= 1 && (std::string(argv[0]) == "--help" || std::string(argv[0]) == "-h")) {
      std::cout << args.help();
      return 0;
    }
    throw Error("usage: locoman export LOG --csv FILE | --candump FILE");
  }
  const std::string path = argv[0];
  if (!args.parse(argc - 1, argv + 1)) return 0;
  const bool csv = !args.get("csv").empty(), candump = !args.get("candump").empty();
  if (csv == candump) throw Error("give exactly one of --csv FILE and --candump FILE");
  // Every argument is checked, and the log read, before the output file is created.
  if (candump) validateCandumpInterfaceName(args.get("interface"));
  const replay::RunLogReader log(path);
  if (log.damaged()) std::cerr << "locoman export: " << log.damage() << "\n";
  replay::ReplaySession session(log, controllerRegistry());
  const std::string file = csv ? args.get("csv") : args.get("candump");
  // FILE.partial renamed onto FILE at the end (runtime/output_dir.hpp); never the log itself.
  AtomicFile out(file, {path}, csv ? "--csv " : "--candump ");
  replay::ExportStats st;
  try {
    st = csv ? replay::exportCsv(session, out.stream()) : replay::exportCandump(session, out.stream(), args.get("interface"));
  } catch (const Error&) {
    if (!out.error().empty()) throw RunFailure(out.error());  // the write failed first (a full disk)
    throw;
  }
  out.commit();
  std::cout << "export: " << st.cycles << " cycles";
  if (candump) std::cout << ", " << st.frames << " frames";
  std::cout << " -> " << file << "\n";
  if (st.divergent_cycles) {
    std::cerr << "locoman export: warning: " << st.divergent_cycles
              << " replayed outputs differ from the log (run replay --verify)\n";
    return 1;
  }
  return 0;
}

}  // namespace locoman::cli
