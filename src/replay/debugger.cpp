#include "locoman/replay/debugger.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <ostream>
#include <sstream>

#include "locoman/core/error.hpp"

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
    // The world's base (the truth record); est.*: what the controller's estimator believed.
    {"base.x", "truth.base.position_m[0]"},
    {"base.y", "truth.base.position_m[1]"},
    {"base.z", "truth.base.position_m[2]"},
    {"base.roll", "truth.base.rpy_rad[0]"},
    {"base.pitch", "truth.base.rpy_rad[1]"},
    {"base.yaw", "truth.base.rpy_rad[2]"},
    {"est.x", "out.diag.estimation.position_m[0]"},
    {"est.y", "out.diag.estimation.position_m[1]"},
    {"est.z", "out.diag.estimation.position_m[2]"},
    {"est.pitch", "out.diag.estimation.rpy_rad[1]"},
    {"mpc.status", "out.diag.mpc.last_status"},
    {"mpc.cost", "out.diag.mpc.last_cost"},
};
const char* const kPrefixes[] = {"", "in.", "out.", "out.diag.", "state.", "truth."};

std::vector<std::string> words(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> w;
  std::string x;
  while (s >> x) w.push_back(x);
  return w;
}

/// A whole number in decimal digits, range-checked (never wraps); throws
/// Error "USAGE: 'TEXT' is not a whole number" / "... is too large".
std::uint64_t parseU64(const std::string& t, const std::string& usage) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec == std::errc::result_out_of_range) throw Error(usage + ": '" + clipEcho(t) + "' is too large");
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
    throw Error(usage + ": '" + clipEcho(t) + "' is not a whole number");
  return v;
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

/// A mission phase index (the mission controller's state and diagnostics, its
/// events and outcomes): named like out.phase, by the controller's phase names.
bool missionPhasePath(const std::string& p) {
  if (endsWith(p, "mission.phase") || endsWith(p, "request.phase") || endsWith(p, "controller.last_phase")) return true;
  return endsWith(p, "].phase") &&
         (p.find(".outcomes[") != std::string::npos || p.find(".events[") != std::string::npos);
}

}  // namespace

std::string clipEcho(const std::string& text) {
  constexpr std::size_t kMax = 80;
  return text.size() <= kMax ? text : text.substr(0, kMax) + "...";
}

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
  // Not there this cycle: a path the records can have (a list's element while the list is short).
  for (const char* prefix : kPrefixes) {
    const std::string full = prefix + p;
    if (schemaField(full)) return full;
  }
  return {};
}

const SchemaField* Debugger::schemaField(const std::string& full) const {
  if (schema_.empty()) {
    schema_ = inputSchema();
    const std::vector<SchemaField> o = outputSchema();
    schema_.insert(schema_.end(), o.begin(), o.end());
    if (s_.state()) {
      const std::vector<SchemaField> st = stateSchema(*s_.state());
      schema_.insert(schema_.end(), st.begin(), st.end());
    }
  }
  return findInSchema(schema_, full);
}

std::string Debugger::cycleRange() const {
  const RunLogReader& log = s_.log();
  if (log.empty()) return "the log holds no readable cycle";
  return "the log holds cycles " + std::to_string(log.firstCycle()) + ".." + std::to_string(log.lastCycle());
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
  // An enum's value by name, from the enum's one table (core/enum_names.hpp).
  EnumNames names;
  FieldValue now;
  if (s_.started() && s_.lookup(path, now))
    names = now.names;
  else if (const SchemaField* f = schemaField(path))
    names = f->names;
  const std::int32_t n = names.value(text.c_str());
  if (n >= 0) {
    value = n;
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

/// A name for enumerated values: phases (the controller's names), every enum
/// by its table (FieldValue::names); a number outside the table says so.
std::string Debugger::symbol(const std::string& path, const FieldValue& v) const {
  const auto n = static_cast<int>(v.asDouble());
  if (path == "out.phase" || missionPhasePath(path)) return n >= 0 ? s_.kind().phaseName(n) : std::string("none");
  if (const char* name = v.name()) return name;
  if (!v.names.empty()) return "not a value of the enum";
  return {};
}

void Debugger::print(const std::string& path) const {
  if (!s_.started()) {
    throw Error("no cycle has run yet (step or goto first)");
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
        const std::string name = symbol(f.path, f.value);
        out_ << f.path << " = " << f.value.text() << (name.empty() ? "" : " (" + name + ")") << "\n";
        ++n;
      }
    if (n) return;
  }
  if (!full.empty())
    throw Error(full + " has no value at cycle " + std::to_string(s_.cycle()) + " (its list is shorter at this cycle)");
  throw Error("no field '" + clipEcho(path) + "' (try print in, print out, print state)");
}

const Debugger::Breakpoint* Debugger::hit(int previous_phase) const {
  for (const Breakpoint& b : breaks_) {
    switch (b.kind) {
      case Breakpoint::Kind::kCycle:
        if (s_.cycle() == b.cycle) return &b;
        break;
      case Breakpoint::Kind::kPhase: {
        const int now = s_.output().phase;
        if (now != previous_phase && std::find(b.phases.begin(), b.phases.end(), now) != b.phases.end()) return &b;
        break;
      }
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
      if (s_.log().empty())
        out_ << "end of the log: it holds no readable cycle\n";
      else
        out_ << "end of the log after cycle " << s_.log().lastCycle() << "\n";
      return;
    }
    ++n;
    if (!s_.outputMatches()) {
      out_ << "cycle " << s_.cycle() << ": the replayed output differs from the log\n";
      if (!diverged_) divergent_cycle_ = s_.cycle();
      diverged_ = true;
      if (stop_at_breaks) break;
    }
    const bool changed = updateWatches(true);
    if (!stop_at_breaks) continue;
    if (const Breakpoint* b = hit(previous_phase)) {
      out_ << "stopped at breakpoint " << b->id << ": " << b->text;
      if (b->kind == Breakpoint::Kind::kPhase) out_ << " (index " << s_.output().phase << ")";
      out_ << "\n";
      break;
    }
    if (changed) break;
  }
  where();
}

void Debugger::info() const {
  const RunLogReader& log = s_.log();
  out_ << "log " << log.path() << ": controller " << log.header().controller << ", "
       << (log.empty() ? std::string("no readable cycle")
                       : "cycles " + std::to_string(log.firstCycle()) + ".." + std::to_string(log.lastCycle()) + " (" +
                             std::to_string(log.cycleCount()) + ")")
       << ", " << log.snapshotCycles().size() << " snapshots, "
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
          "  break phase NAME    stop when the phase becomes NAME (at every phase of that name) or\n"
          "                      index N (";
  for (std::size_t i = 0; i < s_.kind().phase_names.size(); ++i) out_ << (i ? " " : "") << s_.kind().phase_names[i];
  out_ << ")\n"
          "  break when EXPR     stop when PATH OP VALUE holds (OP: < <= > >= == !=; VALUE a number,\n"
          "                      true/false, ok, or a name of the field's enum: status == failed)\n"
          "  delete N            remove breakpoint N\n"
          "  goto N              go to cycle N (through the nearest snapshot)\n"
          "  print PATH          a field or all fields under a prefix (in, out, state, truth)\n"
          "  watch PATH          report PATH's changes; continue stops on them\n"
          "  info                log, position, breakpoints, watches\n"
          "  help, quit\n"
          "paths: in.imu.gyro_radps[1], out.diag.arm.replies_missed, state.arm.state, truth.base.rpy_rad[1];\n"
          "aliases base.pitch, base.x/y/z, base.roll/yaw (the truth), est.x/y/z, est.pitch (the estimate),\n"
          "mpc.status, phase, tick; or a suffix (arm.replies_missed)\n";
}

void Debugger::addBreakpoint(const std::string& spec) {
  const std::vector<std::string> w = words(spec);
  const char* const usage = "break cycle N | break phase NAME | break when PATH OP VALUE";
  if (w.size() < 2) throw Error(usage);
  Breakpoint b;
  b.id = next_id_;
  const RunLogReader& log = s_.log();
  if (w[0] == "cycle") {
    if (w.size() != 2) throw Error("break cycle N");
    b.kind = Breakpoint::Kind::kCycle;
    b.cycle = parseU64(w[1], "break cycle N");
    // A cycle outside the log never runs: the breakpoint could never stop.
    if (!log.hasCycle(b.cycle)) throw Error("break cycle " + w[1] + ": not in the log (" + cycleRange() + ")");
    b.text = "cycle " + w[1];
  } else if (w[0] == "phase") {
    b.kind = Breakpoint::Kind::kPhase;
    std::string name = w[1];  // a mission's phase names may hold spaces
    for (std::size_t i = 2; i < w.size(); ++i) name += " " + w[i];
    const std::vector<std::string>& names = s_.kind().phase_names;
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) b.phases.push_back(static_cast<int>(i));
    std::string known;
    for (std::size_t i = 0; i < names.size(); ++i) known += (i ? ", " : "") + std::to_string(i) + " " + names[i];
    if (b.phases.empty()) {
      if (name.find_first_not_of("0123456789") != std::string::npos)
        throw Error("unknown phase '" + clipEcho(name) + "' (phases: " + known + ")");
      const std::uint64_t index = parseU64(name, "break phase N");
      if (index >= names.size()) throw Error("no phase " + name + " in this log (phases: " + known + ")");
      b.phases.push_back(static_cast<int>(index));
    }
    b.text = "phase " + s_.kind().phaseName(b.phases.front());
  } else if (w[0] == "when") {
    if (w.size() != 4) throw Error("break when PATH OP VALUE (spaces around OP)");
    b.kind = Breakpoint::Kind::kWhen;
    b.path = resolve(w[1]);
    if (b.path.empty()) throw Error("no field '" + clipEcho(w[1]) + "' (print in, print out, print state list them)");
    b.op = w[2];
    if (b.op != "<" && b.op != "<=" && b.op != ">" && b.op != ">=" && b.op != "==" && b.op != "!=")
      throw Error("unknown comparison '" + clipEcho(b.op) + "' (< <= > >= == !=)");
    if (!parseValue(b.path, w[3], b.value)) throw Error("cannot read '" + clipEcho(w[3]) + "' as a value of " + b.path);
    b.text = b.path + " " + b.op + " " + w[3];
  } else {
    throw Error(usage);
  }
  breaks_.push_back(b);
  ++next_id_;
  out_ << "breakpoint " << b.id << ": " << b.text;
  if (b.kind == Breakpoint::Kind::kPhase) {
    out_ << (b.phases.size() > 1 ? " (phase indices" : " (phase index");
    for (std::size_t i = 0; i < b.phases.size(); ++i) out_ << (i ? ", " : " ") << b.phases[i];
    out_ << ")";
  }
  out_ << "\n";
}

void Debugger::dispatch(const std::vector<std::string>& w) {
  const std::string& c = w[0];
  if (c == "help" || c == "h") {
    help();
  } else if (c == "step" || c == "s" || c == "next" || c == "n") {
    if (w.size() > 2) throw Error("step [N]");
    run(w.size() > 1 ? parseU64(w[1], "step N") : 1, false);
  } else if (c == "continue" || c == "c") {
    if (w.size() != 1) throw Error("continue takes no argument");
    run(UINT64_MAX, true);
  } else if (c == "break" || c == "b") {
    std::string spec;
    for (std::size_t i = 1; i < w.size(); ++i) spec += (i > 1 ? " " : "") + w[i];
    addBreakpoint(spec);
  } else if (c == "delete" || c == "d") {
    if (w.size() != 2) throw Error("delete N");
    const std::uint64_t id = parseU64(w[1], "delete N");
    const auto before = breaks_.size();
    for (auto it = breaks_.begin(); it != breaks_.end(); ++it)
      if (static_cast<std::uint64_t>(it->id) == id) {
        breaks_.erase(it);
        break;
      }
    if (breaks_.size() == before) throw Error("no breakpoint " + clipEcho(w[1]));
    out_ << "deleted breakpoint " << id << "\n";
  } else if (c == "goto" || c == "g") {
    if (w.size() != 2) throw Error("goto N");
    const std::uint64_t n = parseU64(w[1], "goto N");
    if (!s_.log().hasCycle(n)) throw Error("goto " + w[1] + ": not in the log (" + cycleRange() + ")");
    const std::string how = s_.gotoCycle(n);
    out_ << "reached cycle " << n << " " << how << "\n";
    if (!s_.outputMatches()) {
      out_ << "cycle " << s_.cycle() << ": the replayed output differs from the log\n";
      if (!diverged_) divergent_cycle_ = s_.cycle();
      diverged_ = true;
    }
    updateWatches(false);
    where();
  } else if (c == "print" || c == "p") {
    if (w.size() != 2) throw Error("print PATH");
    print(w[1]);
  } else if (c == "watch" || c == "w") {
    if (w.size() != 2) throw Error("watch PATH");
    const std::string full = resolve(w[1]);
    if (full.empty()) throw Error("no field '" + clipEcho(w[1]) + "' (print in, print out, print state list them)");
    Watch x;
    x.path = full;
    x.have = s_.lookup(full, x.last);
    watches_.push_back(x);
    out_ << "watching " << full << (x.have ? " = " + x.last.text() : std::string(" (no value at this cycle)")) << "\n";
  } else if (c == "info" || c == "i") {
    info();
  } else {
    throw Error("unknown command '" + clipEcho(c) + "' (help lists them)");
  }
}

bool Debugger::execute(const std::string& line) {
  const std::vector<std::string> w = words(line);
  last_failed_ = false;
  if (w.empty() || w[0][0] == '#') return true;
  if (w[0] == "quit" || w[0] == "q" || w[0] == "exit") return false;
  try {
    dispatch(w);
  } catch (const std::exception& e) {
    last_failed_ = true;
    last_error_ = e.what();
    ++errors_;
    out_ << "error: " << e.what() << "\n";
  }
  return true;
}

}  // namespace locoman::replay
