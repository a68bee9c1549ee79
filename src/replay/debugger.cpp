#include "locoman/replay/debugger.hpp"

#include <cstdlib>
#include <ostream>
#include <sstream>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/core/error.hpp"
#include "locoman/mission/mission_state_machine.hpp"
#include "locoman/qp/qp_solver.hpp"

namespace locoman::replay {

namespace {

struct Alias {
  const char* name;
  const char* path;
};
const Alias kAliases[] = {
    {"tick", "in.tick"},
    {"cycle", "in.tick"},
    {"phase", "out.phase"},
    {"base.x", "in.base.position_m[0]"},
    {"base.y", "in.base.position_m[1]"},
    {"base.z", "in.base.position_m[2]"},
    {"base.roll", "in.base.rpy_rad[0]"},
    {"base.pitch", "in.base.rpy_rad[1]"},
    {"base.yaw", "in.base.rpy_rad[2]"},
    {"mpc.status", "out.diag.mpc.last_status"},
    {"mpc.cost", "out.diag.mpc.last_cost"},
};
const char* const kPrefixes[] = {"", "in.", "out.", "out.diag.", "state."};

std::vector<std::string> words(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> w;
  std::string x;
  while (s >> x) w.push_back(x);
  return w;
}

bool parseU64(const std::string& t, std::uint64_t& v) {
  if (t.empty()) return false;
  char* end = nullptr;
  const unsigned long long x = std::strtoull(t.c_str(), &end, 10);
  if (*end != '\0' || t[0] == '-') return false;
  v = x;
  return true;
}

bool compare(double a, const std::string& op, double b) {
  if (op == "<") return a < b;
  if (op == "<=") return a <= b;
  if (op == ">") return a > b;
  if (op == ">=") return a >= b;
  if (op == "==") return a == b;
  if (op == "!=") return a != b;
  return false;
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// A mission phase index (the mission controller's state and diagnostics): named like out.phase.
bool missionPhasePath(const std::string& p) {
  return endsWith(p, "mission.phase") || endsWith(p, "request.phase") || endsWith(p, "controller.last_phase");
}

}  // namespace

Debugger::Debugger(ReplaySession& session, std::ostream& out) : s_(session), out_(out) {}

std::string Debugger::resolve(const std::string& path) const {
  std::string p = path;
  for (const Alias& a : kAliases)
    if (p == a.name) p = a.path;
  FieldValue v;
  for (const char* prefix : kPrefixes) {
    const std::string full = prefix + p;
    if (s_.lookup(full, v)) return full;
  }
  return {};
}

bool Debugger::parseValue(const std::string& path, const std::string& text, double& value) const {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  if (!text.empty() && *end == '\0') return true;
  if (text == "true" || text == "ok") {
    value = text == "true" ? 1.0 : 0.0;
    return true;
  }
  if (text == "false") {
    value = 0.0;
    return true;
  }
  if (path == "out.phase" || missionPhasePath(path)) {
    const int n = s_.kind().phaseNumber(text);
    if (n >= 0) {
      value = n;
      return true;
    }
  }
  if (endsWith(path, "sub_phase"))
    for (int i = 0; i <= static_cast<int>(SubPhase::kPush); ++i)
      if (text == subPhaseName(static_cast<SubPhase>(i))) {
        value = i;
        return true;
      }
  if (endsWith(path, "arm.state"))
    for (int i = 0; i <= static_cast<int>(ArmState::kFault); ++i)
      if (text == to_string(static_cast<ArmState>(i))) {
        value = i;
        return true;
      }
  return false;
}

void Debugger::where() const {
  if (!s_.started()) {
    out_ << "at the start, next cycle " << s_.nextCycle() << "\n";
    return;
  }
  out_ << "cycle " << s_.cycle() << " phase " << s_.kind().phaseName(s_.output().phase);
  if (!s_.outputMatches()) out_ << " (output DIFFERS from the log)";
  out_ << "\n";
}

/// A name for enumerated values: phases, arm driver states, solver statuses.
std::string Debugger::symbol(const std::string& path, const FieldValue& v) const {
  const auto n = static_cast<int>(v.asDouble());
  if (path == "out.phase" || missionPhasePath(path)) return n >= 0 ? s_.kind().phaseName(n) : std::string("none");
  if (endsWith(path, "sub_phase") && n >= 0 && n <= static_cast<int>(SubPhase::kPush))
    return subPhaseName(static_cast<SubPhase>(n));
  if ((endsWith(path, "mission.status") || endsWith(path, "request.status")) && n >= 0 &&
      n <= static_cast<int>(MissionStatus::kAborted))
    return missionStatusName(static_cast<MissionStatus>(n));
  if ((path.find(".mpc.") != std::string::npos || path.find(".planner.") != std::string::npos) &&
      endsWith(path, ".status") && n >= 0 && n <= static_cast<int>(QpStatus::kInvalidProblem))
    return qpStatusName(static_cast<QpStatus>(n));
  if (endsWith(path, "arm.state") && n >= 0 && n <= static_cast<int>(ArmState::kFault))
    return to_string(static_cast<ArmState>(n));
  if (endsWith(path, "mpc.last_status") && n >= 0 && n <= static_cast<int>(QpStatus::kInvalidProblem))
    return qpStatusName(static_cast<QpStatus>(n));
  return {};
}

void Debugger::print(const std::string& path) const {
  if (!s_.started()) {
    out_ << "no cycle has run yet (step or goto first)\n";
    return;
  }
  const std::string full = resolve(path);
  FieldValue v;
  if (!full.empty() && s_.lookup(full, v)) {
    const std::string name = symbol(full, v);
    out_ << full << " = " << v.text() << (name.empty() ? "" : " (" + name + ")") << "\n";
    return;
  }
  // A prefix: every field under it.
  int n = 0;
  for (const char* prefix : kPrefixes) {
    const std::string want = prefix + path;
    for (const FlatField& f : s_.flatten())
      if (f.path.rfind(want + ".", 0) == 0 || f.path.rfind(want + "[", 0) == 0) {
        out_ << f.path << " = " << f.value.text() << "\n";
        ++n;
      }
    if (n) return;
  }
  out_ << "no field '" << path << "' (try print in, print out, print state)\n";
}

const Debugger::Breakpoint* Debugger::hit(int previous_phase) const {
  for (const Breakpoint& b : breaks_) {
    switch (b.kind) {
      case Breakpoint::Kind::kCycle:
        if (s_.cycle() == b.cycle) return &b;
        break;
      case Breakpoint::Kind::kPhase:
        if (s_.output().phase == b.phase && previous_phase != b.phase) return &b;
        break;
      case Breakpoint::Kind::kWhen: {
        FieldValue v;
        if (s_.lookup(b.path, v) && compare(v.asDouble(), b.op, b.value)) return &b;
        break;
      }
    }
  }
  return nullptr;
}

bool Debugger::updateWatches(bool print) {
  bool changed = false;
  for (Watch& w : watches_) {
    FieldValue v;
    if (!s_.lookup(w.path, v)) continue;
    if (w.have && !v.identical(w.last)) {
      changed = true;
      if (print)
        out_ << "watch " << w.path << ": " << w.last.text() << " -> " << v.text() << " at cycle " << s_.cycle() << "\n";
    }
    w.last = v;
    w.have = true;
  }
  return changed;
}

void Debugger::run(std::uint64_t max_steps, bool stop_at_breaks) {
  std::uint64_t n = 0;
  while (n < max_steps) {
    const int previous_phase = s_.started() ? s_.output().phase : -1;
    if (!s_.step()) {
      out_ << "end of the log after cycle " << s_.log().lastCycle() << "\n";
      return;
    }
    ++n;
    if (!s_.outputMatches()) {
      out_ << "cycle " << s_.cycle() << ": the replayed output differs from the log\n";
      if (stop_at_breaks) break;
    }
    const bool changed = updateWatches(true);
    if (!stop_at_breaks) continue;
    if (const Breakpoint* b = hit(previous_phase)) {
      out_ << "stopped at breakpoint " << b->id << ": " << b->text << "\n";
      break;
    }
    if (changed) break;
  }
  where();
}

void Debugger::info() const {
  const RunLogReader& log = s_.log();
  out_ << "log " << log.path() << ": controller " << log.header().controller << ", cycles " << log.firstCycle()
       << ".." << (log.empty() ? log.firstCycle() : log.lastCycle()) << " (" << log.cycleCount() << "), "
       << log.snapshotCycles().size() << " snapshots, "
       << (log.closed() ? std::string("closed: ") + endReasonName(log.endReason()) : std::string("not closed")) << "\n";
  if (log.damaged()) out_ << "damage: " << log.damage() << "\n";
  if (log.openedByIndex())
    out_ << "opened by its index: blocks are checked when read (" << log.blockReads()
         << " read so far; `replay LOG --verify` checks them all)\n";
  out_ << "command: " << log.header().command_line << "\n";
  out_ << "build: " << log.header().build_id << "\n";
  for (const auto& f : log.header().files) out_ << "config " << f.role << ": " << f.path << "\n";
  for (const auto& p : log.header().params) out_ << "parameter " << p.first << " = " << p.second << "\n";
  out_ << "state: " << (s_.state() ? "snapshotable" : "not exposed by this controller (goto replays from the start)")
       << "\n";
  where();
  for (const Breakpoint& b : breaks_) out_ << "breakpoint " << b.id << ": " << b.text << "\n";
  for (const Watch& w : watches_) out_ << "watch " << w.path << "\n";
}

void Debugger::help() const {
  out_ << "commands:\n"
          "  step [N]            run N cycles (default 1)\n"
          "  continue            run to a breakpoint, a watched change or the end\n"
          "  break cycle N       stop after cycle N\n"
          "  break phase NAME    stop when the phase becomes NAME (";
  for (std::size_t i = 0; i < s_.kind().phase_names.size(); ++i) out_ << (i ? " " : "") << s_.kind().phase_names[i];
  out_ << ")\n"
          "  break when EXPR     stop when PATH OP VALUE holds (OP: < <= > >= == !=)\n"
          "  delete N            remove breakpoint N\n"
          "  goto N              go to cycle N (through the nearest snapshot)\n"
          "  print PATH          a field or all fields under a prefix (in, out, state)\n"
          "  watch PATH          report PATH's changes; continue stops on them\n"
          "  info                log, position, breakpoints, watches\n"
          "  help, quit\n"
          "paths: in.base.rpy_rad[1], out.diag.arm.replies_missed, state.arm.state; aliases base.pitch,\n"
          "base.x/y/z, base.roll/yaw, mpc.status, phase, tick; or a suffix (arm.replies_missed)\n";
}

bool Debugger::execute(const std::string& line) {
  const std::vector<std::string> w = words(line);
  if (w.empty() || w[0][0] == '#') return true;
  const std::string& c = w[0];
  try {
    if (c == "quit" || c == "q" || c == "exit") return false;
    if (c == "help" || c == "h") {
      help();
    } else if (c == "step" || c == "s" || c == "next" || c == "n") {
      std::uint64_t n = 1;
      if (w.size() > 1 && !parseU64(w[1], n)) throw Error("step N: N must be a count");
      run(n, false);
    } else if (c == "continue" || c == "c") {
      run(UINT64_MAX, true);
    } else if (c == "break" || c == "b") {
      if (w.size() < 3) throw Error("break cycle N | break phase NAME | break when PATH OP VALUE");
      Breakpoint b;
      b.id = next_id_;
      if (w[1] == "cycle") {
        b.kind = Breakpoint::Kind::kCycle;
        if (!parseU64(w[2], b.cycle)) throw Error("break cycle N: N must be a cycle number");
        b.text = "cycle " + w[2];
      } else if (w[1] == "phase") {
        b.kind = Breakpoint::Kind::kPhase;
        b.phase = s_.kind().phaseNumber(w[2]);
        std::uint64_t num = 0;
        if (b.phase < 0 && parseU64(w[2], num)) b.phase = static_cast<int>(num);
        if (b.phase < 0) throw Error("unknown phase '" + w[2] + "' (see help)");
        b.text = "phase " + s_.kind().phaseName(b.phase);
      } else if (w[1] == "when") {
        if (w.size() != 5) throw Error("break when PATH OP VALUE (spaces around OP)");
        b.kind = Breakpoint::Kind::kWhen;
        b.path = resolve(w[2]);
        if (b.path.empty()) throw Error("no field '" + w[2] + "'");
        b.op = w[3];
        if (b.op != "<" && b.op != "<=" && b.op != ">" && b.op != ">=" && b.op != "==" && b.op != "!=")
          throw Error("unknown comparison '" + b.op + "'");
        if (!parseValue(b.path, w[4], b.value)) throw Error("cannot read '" + w[4] + "' as a value of " + b.path);
        b.text = b.path + " " + b.op + " " + w[4];
      } else {
        throw Error("break cycle N | break phase NAME | break when PATH OP VALUE");
      }
      breaks_.push_back(b);
      ++next_id_;
      out_ << "breakpoint " << b.id << ": " << b.text << "\n";
    } else if (c == "delete" || c == "d") {
      std::uint64_t id = 0;
      if (w.size() != 2 || !parseU64(w[1], id)) throw Error("delete N");
      const auto before = breaks_.size();
      for (auto it = breaks_.begin(); it != breaks_.end(); ++it)
        if (static_cast<std::uint64_t>(it->id) == id) {
          breaks_.erase(it);
          break;
        }
      if (breaks_.size() == before) throw Error("no breakpoint " + w[1]);
      out_ << "deleted breakpoint " << id << "\n";
    } else if (c == "goto" || c == "g") {
      std::uint64_t n = 0;
      if (w.size() != 2 || !parseU64(w[1], n)) throw Error("goto N: N must be a cycle number");
      const std::string how = s_.gotoCycle(n);
      out_ << "reached cycle " << n << " " << how << "\n";
      updateWatches(false);
      where();
    } else if (c == "print" || c == "p") {
      if (w.size() != 2) throw Error("print PATH");
      print(w[1]);
    } else if (c == "watch" || c == "w") {
      if (w.size() != 2) throw Error("watch PATH");
      const std::string full = resolve(w[1]);
      if (full.empty()) throw Error("no field '" + w[1] + "'");
      Watch x;
      x.path = full;
      x.have = s_.lookup(full, x.last);
      watches_.push_back(x);
      out_ << "watching " << full << " = " << x.last.text() << "\n";
    } else if (c == "info" || c == "i") {
      info();
    } else {
      throw Error("unknown command '" + c + "' (help lists them)");
    }
  } catch (const std::exception& e) {
    out_ << "error: " << e.what() << "\n";
  }
  return true;
}

}  // namespace locoman::replay
