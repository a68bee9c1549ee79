// locoman replay: verify a run log bit for bit, or step through it in the
// replay debugger (replay/debugger.hpp).

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/core/error.hpp"
#include "locoman/replay/debugger.hpp"
#include "locoman/replay/replay_session.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "run_log_support.hpp"

#ifdef LOCOMAN_HAVE_LIBEDIT
#include <editline/readline.h>
#endif

namespace locoman::cli {
namespace {

std::vector<std::string> splitCommands(const std::string& s) {
  std::vector<std::string> v;
  std::string cur;
  for (char c : s) {
    if (c == ';') {
      v.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) v.push_back(cur);
  return v;
}

int verify(const replay::RunLogReader& log) {
  const replay::VerifyReport r = replay::verifyLog(log, controllerRegistry());
  if (r.identical) {
    std::cout << r.cycles << " cycles replayed, identical";
    if (log.damaged()) std::cout << " (up to the damage; the rest is unreadable)";
    std::cout << "\n";
    return 0;
  }
  std::cout << "cycle " << r.divergent_cycle << ": the replayed output differs from the log (" << r.cycles
            << " cycles replayed)\n";
  if (r.fields_cycle != r.divergent_cycle) {
    if (r.fields.empty() && r.fields_cycle == 0) {
      std::cout << "  only the output's hash is logged there, and no later cycle has a full output\n";
    } else {
      std::cout << "  only the output's hash is logged there; fields that differ at cycle " << r.fields_cycle
                << ", the next full record:\n";
    }
  }
  for (const auto& f : r.fields) std::cout << "  " << f.path << ": logged " << f.a << ", replayed " << f.b << "\n";
  return 1;
}

int interactive(replay::Debugger& dbg) {
  const bool tty = isatty(STDIN_FILENO);
#ifdef LOCOMAN_HAVE_LIBEDIT
  if (tty) {
    std::cout << "locoman replay debugger; help lists the commands\n";
    while (char* line = readline("(replay) ")) {
      const std::string l = line;
      std::free(line);
      if (!l.empty()) add_history(l.c_str());
      if (!dbg.execute(l)) return 0;
      std::cout.flush();
    }
    return 0;
  }
#endif
  std::string line;
  while (true) {
    if (tty) std::cout << "(replay) " << std::flush;
    if (!std::getline(std::cin, line)) break;
    if (!dbg.execute(line)) break;
  }
  return 0;
}

}  // namespace

int replayCommand(int argc, char** argv) {
  Args args("replay LOG",
            "Replay a run log (DIR/run.lmlog). --verify rebuilds the controller from the configs in the log's\n"
            "header, feeds it the logged inputs and compares every output (exit 0 identical, 1 different).\n"
            "Without --verify: the replay debugger; commands from the terminal (line editing, history) or from\n"
            "stdin when it is not one (step [N], continue, break cycle|phase|when, goto N, print PATH,\n"
            "watch PATH, info, help, quit).",
            {{"verify", "", "replay every cycle and compare the outputs", ""},
             {"break", "SPECS", "breakpoints before the session, ';'-separated (e.g. 'phase walking;cycle 500')", ""},
             {"exec", "CMDS", "run these ';'-separated commands and exit (e.g. 'continue;print base.pitch')", ""}});
  if (argc < 1 || std::string(argv[0]).rfind("--", 0) == 0) {
    if (argc >= 1 && (std::string(argv[0]) == "--help" || std::string(argv[0]) == "-h")) {
      std::cout << args.help();
      return 0;
    }
    throw Error("usage: locoman replay LOG [--verify] [--break SPECS] [--exec CMDS] (see --help)");
  }
  const std::string path = argv[0];
  if (!args.parse(argc - 1, argv + 1)) return 0;
  // --verify reads every block anyway: check them all first. The debugger seeks: open by the index.
  const replay::RunLogReader log(path, args.flag("verify") ? replay::LogOpen::kVerifyAll : replay::LogOpen::kByIndex);
  if (log.damaged()) std::cerr << "locoman replay: " << log.damage() << "\n";
  if (log.header().build_id != replay::buildId())
    std::cerr << "locoman replay: note: the log was written by '" << log.header().build_id << "', this is '"
              << replay::buildId() << "'\n";
  if (args.flag("verify")) return verify(log);

  replay::ReplaySession session(log, controllerRegistry());
  replay::Debugger dbg(session, std::cout);
  for (const std::string& b : splitCommands(args.get("break"))) dbg.execute("break " + b);
  if (args.given("exec")) {
    for (const std::string& c : splitCommands(args.get("exec")))
      if (!dbg.execute(c)) break;
    return 0;
  }
  return interactive(dbg);
}

}  // namespace locoman::cli
