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
            "(outputs logged only as hashes are rebuilt by replaying both logs). Exit 0 identical, 1 different\n"
            "or either log damaged (the readable cycles are still compared).",
            {});
  if (argc >= 1 && (std::string(argv[0]) == "--help" || std::string(argv[0]) == "-h")) {
    std::cout << args.help();
    return 0;
  }
  if (argc != 2) throw Error("usage: locoman diff A.lmlog B.lmlog");
  const replay::RunLogReader a(argv[0]), b(argv[1]);
  printDamage("locoman diff: A: ", a);
  printDamage("locoman diff: B: ", b);
  // Two logs are compared only when both are whole; a damaged one's readable cycles are still
  // compared (to show what is known), but the answer is exit 1, never "identical".
  const bool whole = !a.damaged() && !b.damaged();
  const std::string damaged = std::string(a.damaged() && b.damaged() ? "A and B are" : a.damaged() ? "A is" : "B is") +
                              " damaged (above): this compares only the readable cycles, not whole logs";
  const replay::LogDiff d = replay::diffLogs(a, b, &controllerRegistry());
  for (const auto& c : d.config_differences) std::cout << "header: " << c << "\n";
  if (d.identical) {
    if (!whole) {
      std::cout << "the readable cycles are identical (A " << a.cycleCount() << ", B " << b.cycleCount()
                << " cycles), but " << damaged << "\n";
      return 1;
    }
    std::cout << a.cycleCount() << " cycles, identical inputs and outputs\n";
    return 0;
  }
  if (d.what == "length") {
    std::cout << "cycle " << d.cycle << ": " << d.note << (whole ? "" : "; " + damaged) << "\n";
    return 1;
  }
  if (d.fields.empty()) {
    // Never an empty list: what is known instead (the note says which records each log holds).
    std::cout << "cycle " << d.cycle << ": the " << d.what << "s differ: " << d.note << "\n";
  } else {
    std::cout << "cycle " << d.cycle << ": the " << d.what << "s differ";
    if (!d.note.empty()) std::cout << " (" << d.note << ")";
    std::cout << "\n";
    for (const auto& f : d.fields) std::cout << "  " << f.path << ": A " << f.a << ", B " << f.b << "\n";
  }
  if (!whole) std::cout << "note: " << damaged << "\n";
  return 1;
}

}  // namespace locoman::cli
