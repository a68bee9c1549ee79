// locoman diff: the first cycle where two run logs differ.

#include <iostream>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/core/error.hpp"
#include "locoman/replay/replay_session.hpp"
#include "run_log_support.hpp"

namespace locoman::cli {

int diffCommand(int argc, char** argv) {
  Args args("diff A.lmlog B.lmlog",
            "The first cycle where two run logs differ, in inputs or outputs, with the differing fields\n"
            "(outputs logged only as hashes are rebuilt by replaying both logs). Exit 0 identical, 1 different.",
            {});
  if (argc >= 1 && (std::string(argv[0]) == "--help" || std::string(argv[0]) == "-h")) {
    std::cout << args.help();
    return 0;
  }
  if (argc != 2) throw Error("usage: locoman diff A.lmlog B.lmlog");
  const replay::RunLogReader a(argv[0]), b(argv[1]);
  if (a.damaged()) std::cerr << "locoman diff: A: " << a.damage() << "\n";
  if (b.damaged()) std::cerr << "locoman diff: B: " << b.damage() << "\n";
  const replay::LogDiff d = replay::diffLogs(a, b, &controllerRegistry());
  for (const auto& c : d.config_differences) std::cout << "header: " << c << "\n";
  if (d.identical) {
    std::cout << a.cycleCount() << " cycles, identical inputs and outputs\n";
    return 0;
  }
  if (d.what == "length") {
    std::cout << "cycle " << d.cycle << ": " << d.note << "\n";
    return 1;
  }
  std::cout << "cycle " << d.cycle << ": the " << d.what << "s differ";
  if (!d.note.empty()) std::cout << " (" << d.note << ")";
  std::cout << "\n";
  for (const auto& f : d.fields) std::cout << "  " << f.path << ": A " << f.a << ", B " << f.b << "\n";
  return 1;
}

}  // namespace locoman::cli
