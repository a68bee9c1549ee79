// locoman replay: verify a run log bit for bit, or step through it in the
// replay debugger (replay/debugger.hpp).

#include <unistd.h>

#include <cstdio>
#include <cstring>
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
#include "sim_what_if.hpp"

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

/// The differing fields, or what is known when there is none to list.
void printDivergence(const replay::RunLogReader& log, const replay::VerifyReport& r) {
  const std::string n = std::to_string(r.divergent_cycle);
  std::cout << "cycle " << n << ": the replayed output differs from the log (" << r.cycles << " cycles replayed)\n";
  const auto list = [&](const char* intro) {
    std::cout << intro;
    for (const auto& f : r.fields) std::cout << "  " << f.path << ": logged " << f.a << ", replayed " << f.b << "\n";
  };
  if (r.divergent_full) {
    if (!r.fields.empty()) return list("  fields that differ:\n");
    std::cout << "  the log holds the input and the full output record of cycle " << n
              << "; the output hashes differ, yet every field of the two outputs is equal as compared field by field\n";
    return;
  }
  std::cout << "  the log holds the input and only the output's hash for cycle " << n
            << ": the output hash differs, which fields differ cannot be told there\n";
  if (!r.has_fields_cycle) {
    std::cout << "  no later cycle has a full output record (the log ends at cycle " << log.lastCycle() << ")\n";
  } else if (r.fields.empty()) {
    std::cout << "  at cycle " << r.fields_cycle
              << ", the next cycle with a full output record, the replayed output equals the logged one in every field\n";
  } else {
    list(("  fields that differ at cycle " + std::to_string(r.fields_cycle) + ", the next cycle with a full output record:\n")
             .c_str());
  }
}

/// Exit 0 only when every cycle of a whole log was replayed and is identical; a damaged log is exit 1
/// (the damage is on stderr) unless `allow_damaged`, which accepts the readable cycles and says which.
int verify(const replay::RunLogReader& log, bool allow_damaged) {
  const replay::LogCompleteness& whole = log.completeness();
  const replay::VerifyReport r = replay::verifyLog(log, controllerRegistry());
  if (!r.identical) {
    printDivergence(log, r);
    return kExitRunFailed;
  }
  const std::string range = log.empty() ? std::string()
                                        : "cycles " + std::to_string(log.firstCycle()) + ".." + std::to_string(log.lastCycle());
  if (whole.whole()) {
    if (log.empty()) {
      std::cout << "0 cycles replayed: the log holds no cycle, nothing was verified\n";
      return kExitRunFailed;
    }
    std::cout << r.cycles << " cycles replayed, identical\n";
    return kExitOk;
  }
  const std::string where = "the log is damaged at byte " + std::to_string(whole.firstBadByte()) + " (" +
                            whole.damage.front().what + ")";
  if (log.empty()) {
    std::cout << "0 cycles replayed: no cycle is readable, nothing was verified (" << where << ")\n";
    return kExitRunFailed;
  }
  if (whole.allCyclesRead()) {
    std::cout << r.cycles << " cycles replayed, identical: every cycle was compared, but " << where;
    if (allow_damaged) {
      std::cout << "; accepted by --allow-damaged\n";
      return kExitOk;
    }
    std::cout << ": the log is not whole, so it is not verified (--allow-damaged accepts it)\n";
    return kExitRunFailed;
  }
  if (allow_damaged) {
    std::cout << r.cycles << " cycles replayed, identical: ONLY A PREFIX WAS VERIFIED, " << range << " (" << where
              << "; the cycles after " << log.lastCycle() << " were not read), accepted by --allow-damaged\n";
    return kExitOk;
  }
  std::cout << r.cycles << " cycles replayed, identical up to the damage: NOT VERIFIED, only " << range
            << " could be read (" << where << "; --allow-damaged verifies the readable prefix)\n";
  return kExitRunFailed;
}

/// A script's exit status once its commands ran: 1 if the replay diverged from the log.
int scriptStatus(const replay::Debugger& dbg) {
  if (!dbg.diverged()) return kExitOk;
  std::cerr << "locoman replay: the replayed output differs from the log at cycle " << dbg.divergentCycle() << "\n";
  return kExitRunFailed;
}

/// Runs one command of a script (--exec, stdin that is not a terminal).
/// False: stop the script (quit, or the command failed: `failed` is set and
/// the reason is on stderr, since later commands may depend on this one).
bool scriptCommand(replay::Debugger& dbg, const std::string& command, std::size_t number, bool& failed) {
  if (!dbg.execute(command)) return false;
  if (!dbg.lastFailed()) return true;
  std::cout.flush();
  std::cerr << "locoman replay: command " << number << " '" << replay::clipEcho(command) << "' failed: " << replay::clipEcho(dbg.lastError())
            << "; the rest of the script is not run\n";
  failed = true;
  return false;
}

#ifdef LOCOMAN_HAVE_LIBEDIT
// Tab completion: commands as the first word, then paths (a component at a time), phase and
// keyword names (Debugger::complete). The line editor's callbacks are plain functions: the one
// interactive debugger is reached through this pointer while it reads lines.
const replay::Debugger* completing = nullptr;
std::vector<std::string> candidates;

char* nextCandidate(const char*, int state) {
  static std::size_t next = 0;
  if (state == 0) next = 0;
  if (next >= candidates.size()) return nullptr;
  return strdup(candidates[next++].c_str());
}

char** completeWord(const char* text, int start, int) {
  rl_attempted_completion_over = 1;  // never file names
  if (!completing) return nullptr;
  const std::string before(rl_line_buffer, rl_line_buffer + start);
  const bool first = before.find_first_not_of(" \t") == std::string::npos;
  candidates = completing->complete(text, first);
  // A path's component ending in '.' or '[' goes on: no space after it.
  const bool more = candidates.size() == 1 && !candidates[0].empty() &&
                    (candidates[0].back() == '.' || candidates[0].back() == '[');
  rl_completion_append_character = more ? '\0' : ' ';
  return rl_completion_matches(text, nextCandidate);
}
#endif

int interactive(replay::Debugger& dbg) {
  const bool tty = isatty(STDIN_FILENO);
#ifdef LOCOMAN_HAVE_LIBEDIT
  if (tty) {
    std::cout << "locoman replay debugger; help lists the commands (tab completes commands and paths)\n";
    completing = &dbg;
    static char breaks[] = " \t\n()!<>=&|+*/,;";
    rl_completer_word_break_characters = breaks;
    rl_attempted_completion_function = completeWord;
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
  if (tty) {
    while (true) {
      std::cout << "(replay) " << std::flush;
      if (!std::getline(std::cin, line)) break;
      if (!dbg.execute(line)) break;
    }
    return kExitOk;  // at a terminal the user sees each error as it happens
  }
  // Piped: a script, whose caller learns from the exit status that it failed.
  bool failed = false;
  for (std::size_t n = 1; std::getline(std::cin, line); ++n)
    if (!scriptCommand(dbg, line, n, failed)) break;
  return failed ? kExitRunFailed : scriptStatus(dbg);
}

/// `replay LOG --set ...` without --exec: the first cycle whose output differs and its fields.
/// Exit 0: the replay ran (whether or not the change made a difference; the report says).
int whatIf(const replay::RunLogReader& log, const replay::LogHeader& header, const std::vector<ConfigOverride>& overrides,
           const std::string& from_text) {
  std::uint64_t from = log.empty() ? 0 : log.firstCycle();
  if (!from_text.empty()) {
    char* end = nullptr;
    from = std::strtoull(from_text.c_str(), &end, 10);
    if (from_text.find_first_not_of("0123456789") != std::string::npos || !log.hasCycle(from))
      throw Error("--from '" + replay::clipEcho(from_text) + "': not a cycle of the log (" +
                  (log.empty() ? std::string("it holds none")
                               : "cycles " + std::to_string(log.firstCycle()) + ".." + std::to_string(log.lastCycle())) +
                  ")");
  }
  std::string changes;
  for (const ConfigOverride& o : overrides) changes += (changes.empty() ? "" : " ") + o.text();
  // The changed controller is built before anything runs: a key its file does not know is bad input.
  replay::ReplaySession check(log, controllerRegistry(), header);
  const replay::WhatIfReport r = replay::whatIf(log, controllerRegistry(), header, from);
  std::cout << "what-if " << changes << " (open loop: the logged inputs";
  if (from != log.firstCycle()) std::cout << ", from the snapshot before cycle " << from;
  std::cout << ")\n";
  if (r.identical) {
    std::cout << r.cycles << " cycles replayed: every output equals the recording\n";
    return kExitOk;
  }
  std::cout << "the outputs first differ from the recording at cycle " << r.divergent_cycle << " (t = "
            << replay::secondsText(r.divergent_cycle) << " s, phase " << check.kind().phaseName(r.phase) << ", "
            << r.cycles << " cycles replayed)\n";
  constexpr std::size_t kMaxFields = 30;
  std::cout << "  " << r.fields.size() << (r.fields.size() == 1 ? " field differs" : " fields differ")
            << " (recorded -> what-if):\n";
  for (std::size_t i = 0; i < r.fields.size() && i < kMaxFields; ++i)
    std::cout << "  " << r.fields[i].path << ": " << r.fields[i].a << " -> " << r.fields[i].b << "\n";
  if (r.fields.size() > kMaxFields)
    std::cout << "  and " << r.fields.size() - kMaxFields << " more (replay LOG --set ... --exec 'goto "
              << r.divergent_cycle << ";print out' shows them all)\n";
  return kExitOk;
}

}  // namespace

int replayCommand(int argc, char** argv) {
  Args args("replay LOG",
            "Replay a run log (DIR/run.lmlog). --verify rebuilds the controller from the configs in the log's\n"
            "header, feeds it the logged inputs and compares every output (exit 0: every cycle of a whole log\n"
            "identical; 1: different, or the log is damaged: cut, a bad block, appended bytes, no cycle).\n"
            "Without --verify: the replay debugger; commands from the terminal (line editing, history) or from\n"
            "stdin when it is not one (step [N], continue, reverse-step [N], reverse-continue, reverse-finish,\n"
            "break cycle|phase|when EXPR|while EXPR, ignore, delete, goto N|Ts|phase NAME, print [-full] PATH,\n"
            "fields, watch PATH, trace, where, info, help, quit; tab completes commands and paths).\n"
            "A script (--exec, or stdin that is not a terminal) exits 1 at its\n"
            "first failing command (the rest is not run) or when the replay differs from the log.\n"
            "`locoman replay --fields` prints every field of the input and output records (docs/replay.md).",
            {{"verify", "", "replay every cycle and compare the outputs", ""},
             {"allow-damaged", "", "with --verify: accept a damaged log's readable cycles (exit 0 if they are identical)", ""},
             {"break", "SPECS", "breakpoints before the session, ';'-separated (e.g. 'phase walking;cycle 500')", ""},
             {"exec", "CMDS", "run these ';'-separated commands and exit (e.g. 'continue;print base.pitch')", ""},
             {"set", "PATH=VALUE",
              "what-if: rebuild the controller with this config value changed (mpc.*, pose.*, planner.*, robot.*, "
              "locomotion.*, mission_controller.*, a mission value, or a parameter: controller=locomanip), feed it "
              "the logged inputs and report where the outputs first differ from the recording; with --exec the "
              "debugger runs on the changed controller; repeatable", "", OptionKind::kRepeatedText},
             {"from", "CYCLE", "what-if: start from the snapshot before this cycle (default: the first cycle)", ""},
             {"sim", "",
              "what-if closed loop: run the recorded run again in the simulator from tick 0 with the --set changes "
              "(none: the same run), write a new run log in --out and report where it first differs from the "
              "recording (docs/replay.md)", ""},
             {"out", "DIR", "with --sim: the new run's output folder", "out/what-if", OptionKind::kOutputDir}});
  if (argc < 1 || std::string(argv[0]).rfind("--", 0) == 0) {
    if (argc >= 1 && (std::string(argv[0]) == "--help" || std::string(argv[0]) == "-h")) {
      std::cout << args.help();
      return 0;
    }
    if (argc == 1 && std::string(argv[0]) == "--fields") {
      std::cout << replay::recordTablesMarkdown();
      return 0;
    }
    throw Error(
        "usage: locoman replay LOG [--verify] [--break SPECS] [--exec CMDS] [--set PATH=VALUE [--from CYCLE]], or locoman replay --fields (see --help)");
  }
  const std::string path = argv[0];
  if (!args.parse(argc - 1, argv + 1)) return 0;
  if (args.flag("allow-damaged") && !args.flag("verify"))
    throw Error("--allow-damaged goes with --verify (the debugger reads any log's readable cycles)");
  // --verify reads every block anyway: check them all first. The debugger seeks: open by the index.
  const replay::RunLogReader log(path, args.flag("verify") ? replay::LogOpen::kVerifyAll : replay::LogOpen::kByIndex);
  printDamage("locoman replay: ", log);
  if (log.header().build_id != replay::buildId())
    std::cerr << "locoman replay: note: the log was written by '" << log.header().build_id << "', this is '"
              << replay::buildId() << "'\n";
  if (args.flag("verify")) {
    if (!args.getAll("set").empty()) throw Error("--set goes without --verify (a changed controller is not verified)");
    if (args.flag("sim")) throw Error("--sim goes without --verify (verify the new run's log after it)");
    return verify(log, args.flag("allow-damaged"));
  }
  const std::vector<ConfigOverride> overrides = parseConfigOverrides(args.getAll("set"));
  if (args.flag("sim")) {
    // The simulator's state is not in the log: a closed-loop what-if runs again from tick 0.
    if (!args.get("from").empty())
      throw Error("--from goes without --sim: the log holds the controller's snapshots, not the simulator's, so a "
                  "closed-loop what-if runs again from tick 0 (the simulation is deterministic)");
    if (args.given("exec") || !args.get("break").empty()) throw Error("--sim goes without --exec and --break");
    return simWhatIf(log, path, overrides, args.get("out"));
  }
  if (args.given("out")) throw Error("--out goes with --sim");
  if (!args.get("from").empty() && overrides.empty()) throw Error("--from goes with --set (a what-if replay)");
  // A what-if replay: the header's texts changed as `run --set` changes the files (checked by
  // building the controller once: a key no file has is bad input, nothing runs).
  const replay::LogHeader header = replay::headerWithOverrides(log.header(), overrides);
  if (!overrides.empty() && !args.given("exec") && args.get("break").empty())
    return whatIf(log, header, overrides, args.get("from"));

  replay::ReplaySession session(log, controllerRegistry(), header);
  replay::Debugger dbg(session, std::cout);
  // A breakpoint that cannot be set is bad input: nothing runs.
  for (const std::string& b : splitCommands(args.get("break"))) {
    if (b.find_first_not_of(" \t") == std::string::npos) continue;
    try {
      dbg.addBreakpoint(b);
    } catch (const Error& e) {
      throw Error("--break '" + replay::clipEcho(b) + "': " + e.what());
    }
  }
  if (args.given("exec")) {
    bool failed = false;
    std::size_t n = 0;
    for (const std::string& c : splitCommands(args.get("exec")))
      if (!scriptCommand(dbg, c, ++n, failed)) break;
    return failed ? kExitRunFailed : scriptStatus(dbg);
  }
  return interactive(dbg);
}

}  // namespace locoman::cli
