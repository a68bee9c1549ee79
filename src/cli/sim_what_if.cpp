#include "sim_what_if.hpp"

#include <filesystem>
#include <iostream>
#include <sstream>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/core/error.hpp"
#include "locoman/replay/debugger.hpp"
#include "locoman/replay/replay_session.hpp"
#include "run_log_support.hpp"

namespace locoman::cli {

namespace {

/// The words of the header's command line ("locoman run MISSION --out DIR ..."; written joined by
/// spaces, so a path with a space in it does not come back: refused then, as bad input).
std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> w;
  std::istringstream in(line);
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

/// A config text without the first line a --set writes ("# SOURCE with --set ...": the source is the
/// file's path in a run, "the ROLE config stored in LOG" in headerWithOverrides); the rest is the YAML.
std::string withoutOverrideHead(const std::string& text) {
  if (text.rfind("# ", 0) != 0) return text;
  const std::size_t end = text.find('\n');
  const std::string head = text.substr(0, end);
  if (head.find(" with --set ") == std::string::npos || end == std::string::npos) return text;
  return text.substr(end + 1);
}

/// Each config text and parameter of `expected` against `rebuilt`: what differs, one line each.
std::vector<std::string> headerDifferences(const replay::LogHeader& expected, const replay::LogHeader& rebuilt) {
  std::vector<std::string> d;
  for (const replay::LogConfigFile& f : expected.files) {
    if (!rebuilt.hasFile(f.role)) d.push_back("the " + f.role + " config is missing from the rebuilt run");
    else if (withoutOverrideHead(rebuilt.file(f.role).text) != withoutOverrideHead(f.text))
      d.push_back("the " + f.role + " config (" + rebuilt.file(f.role).path + ") differs from the recording's" +
                  " with the change applied");
  }
  for (const replay::LogConfigFile& f : rebuilt.files)
    if (!expected.hasFile(f.role)) d.push_back("the rebuilt run has a " + f.role + " config the recording has not");
  for (const auto& [k, v] : expected.params)
    if (rebuilt.param(k, "\x01") != v) d.push_back("parameter " + k + ": recorded " + v + ", rebuilt " + rebuilt.param(k));
  for (const auto& [k, v] : rebuilt.params)
    if (expected.param(k, "\x01") == "\x01") d.push_back("parameter " + k + " only in the rebuilt run");
  return d;
}

}  // namespace

int simWhatIf(const replay::RunLogReader& log, const std::string& log_path, const std::vector<ConfigOverride>& overrides,
              const std::string& out_dir) {
  const replay::LogHeader& recorded = log.header();
  // The new run replaces its folder's run.lmlog: never the recording's own folder.
  {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path a = fs::weakly_canonical(fs::absolute(log_path).parent_path(), ec);
    const fs::path b = fs::weakly_canonical(fs::absolute(out_dir), ec);
    if (a == b) throw Error("--out " + out_dir + ": the recording's own folder (the new run would replace its log)");
  }
  // What the rebuilt run's header must be: the recording's with the change (bad input if no config takes it).
  const replay::LogHeader expected = replay::headerWithOverrides(recorded, overrides);
  std::vector<std::string> w = words(recorded.command_line);
  if (w.size() < 2 || w[0] != "locoman" || (w[1] != "run" && w[1] != "walk" && w[1] != "stand"))
    throw Error("--sim: the log's command line '" + replay::clipEcho(recorded.command_line) +
                "' is not a simulated run (run, walk or stand) to run again");
  // The recorded arguments without --out and --realtime (values kept as given); a real bus is refused.
  std::vector<std::string> argv_words;
  for (std::size_t i = 2; i < w.size(); ++i) {
    const std::string& a = w[i];
    if (a == "--out" || a == "--arm-bus" || a == "--reply-wait-us") {
      if (a == "--arm-bus" && i + 1 < w.size() && w[i + 1] != "sim")
        throw Error("--sim: the recorded run drove a real bus (--arm-bus " + w[i + 1] + "): not simulated");
      ++i;
      continue;
    }
    if (a.rfind("--out=", 0) == 0 || a.rfind("--arm-bus=", 0) == 0 || a.rfind("--reply-wait-us=", 0) == 0) {
      if (a.rfind("--arm-bus=", 0) == 0 && a != "--arm-bus=sim")
        throw Error("--sim: the recorded run drove a real bus (" + a + "): not simulated");
      continue;
    }
    if (a == "--realtime") continue;
    argv_words.push_back(a);
  }
  // The mission's controller variant, a header parameter, is the run command's option of that name
  // (--controller locomanip), replacing the recorded one; any other change is a --set.
  for (const ConfigOverride& o : overrides) {
    if (o.path == "controller" && w[1] == "run") {
      const std::string option = "--" + o.path;
      for (std::size_t i = 0; i < argv_words.size(); ++i)
        if (argv_words[i] == option && i + 1 < argv_words.size()) {
          argv_words.erase(argv_words.begin() + static_cast<std::ptrdiff_t>(i),
                           argv_words.begin() + static_cast<std::ptrdiff_t>(i + 2));
          break;
        }
      argv_words.push_back(option);
      argv_words.push_back(o.value);
      continue;
    }
    argv_words.push_back("--set");
    argv_words.push_back(o.path + "=" + o.value);
  }
  argv_words.push_back("--out");
  argv_words.push_back(out_dir);
  std::string shown = "locoman " + w[1];
  for (const std::string& a : argv_words) shown += " " + a;
  std::cout << "what-if --sim (closed loop: the simulator run again from tick 0 with the change): " << shown << "\n";
  std::vector<char*> argv;
  for (std::string& a : argv_words) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int argc = static_cast<int>(argv.size()) - 1;
  const int rc = w[1] == "run" ? runCommand(argc, argv.data())
                 : w[1] == "walk" ? walkCommand(argc, argv.data())
                                  : standCommand(argc, argv.data());
  if (rc == kExitBadInput) return kExitBadInput;  // the run said why (a value out of range, ...)
  const std::string new_log = (std::filesystem::path(out_dir) / "run.lmlog").string();
  if (!std::filesystem::exists(new_log)) {
    std::cerr << "locoman replay: the rebuilt run wrote no log (" << new_log << ")\n";
    return kExitRunFailed;
  }
  const replay::RunLogReader b(new_log);
  const std::vector<std::string> diffs = headerDifferences(expected, b.header());
  if (!diffs.empty()) {
    for (const std::string& d : diffs) std::cerr << "locoman replay: --sim: " << d << "\n";
    std::cerr << "locoman replay: --sim: the run rebuilt from the command line is not the recorded one with the "
                 "change (a file on disk changed since the run?): not compared\n";
    return kExitRunFailed;
  }
  if (b.header().build_id != recorded.build_id)
    std::cout << "note: the recording was written by '" << recorded.build_id << "', the new run by '"
              << b.header().build_id << "'\n";
  const replay::LogDiff d = replay::diffLogs(log, b, &controllerRegistry());
  std::cout << "what-if --sim: new run log " << new_log << " (" << b.cycleCount() << " cycles; the recording "
            << log_path << " " << log.cycleCount() << ")\n";
  if (d.identical) {
    std::cout << "the new run equals the recording: every input and output of " << log.cycleCount()
              << " cycles identical\n";
    return kExitOk;
  }
  std::cout << "the new run first differs from the recording at cycle " << d.cycle << " (t = "
            << replay::secondsText(d.cycle) << " s): the " << d.what << "s";
  if (!d.note.empty()) std::cout << " (" << d.note << ")";
  std::cout << "\n";
  constexpr std::size_t kMaxFields = 30;
  std::cout << "  " << d.fields.size() << (d.fields.size() == 1 ? " field differs" : " fields differ")
            << " (recorded -> what-if):\n";
  for (std::size_t i = 0; i < d.fields.size() && i < kMaxFields; ++i)
    std::cout << "  " << d.fields[i].path << ": " << d.fields[i].a << " -> " << d.fields[i].b << "\n";
  if (d.fields.size() > kMaxFields)
    std::cout << "  and " << d.fields.size() - kMaxFields << " more (locoman diff " << log_path << " " << new_log
              << ")\n";
  return kExitOk;
}

}  // namespace locoman::cli
