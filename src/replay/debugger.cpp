#include "locoman/replay/debugger.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <map>
#include <ostream>
#include <sstream>

#include "locoman/core/error.hpp"
#include "locoman/core/tick.hpp"
#include "locoman/runtime/output_dir.hpp"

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

const char* const kCommands[] = {"step", "continue", "reverse-step", "reverse-continue", "reverse-finish", "break",
                                 "ignore", "delete", "goto", "print", "fields", "watch", "trace", "where", "info",
                                 "help", "quit"};

std::string seconds(std::uint64_t cycle) { return secondsText(cycle); }

/// The unit a field's name ends in (docs/architecture.md: SI units in names), or empty.
const char* unitOf(const std::string& path) {
  static const std::pair<const char*, const char*> kUnits[] = {
      {"_radps2", "rad/s^2"}, {"_radps", "rad/s"}, {"_rad", "rad"},   {"_mps2", "m/s^2"}, {"_mps", "m/s"},
      {"_m", "m"},            {"_nms", "N m s"},   {"_nm", "N m"},    {"_n", "N"},        {"_s", "s"},
      {"_kgm2", "kg m^2"},    {"_kg", "kg"},       {"_hz", "Hz"},     {"_ns", "ns"},      {"_w", "W"},
      {"_v", "V"},            {"_deg", "deg"}};
  // The nearest component that names a unit: "force_on_object_n[2]" is in N, so is
  // "foot_force_world_n[0].xyz[1]".
  std::size_t end = path.size();
  while (end > 0) {
    const std::size_t dot = path.rfind('.', end - 1);
    const std::size_t begin = dot == std::string::npos ? 0 : dot + 1;
    std::string name = path.substr(begin, end - begin);
    if (const std::size_t b = name.find('['); b != std::string::npos) name.resize(b);
    for (const auto& [suffix, unit] : kUnits)
      if (endsWith(name, suffix)) return unit;
    if (dot == std::string::npos) break;
    end = dot;
  }
  return "";
}

/// "x[3]" -> base "x", index 3; false if the path does not end in a number index.
bool trailingIndex(const std::string& path, std::string& base, long& index) {
  if (path.empty() || path.back() != ']') return false;
  const std::size_t open = path.rfind('[');
  if (open == std::string::npos || open + 2 > path.size() - 1) return false;
  const std::string digits = path.substr(open + 1, path.size() - open - 2);
  if (digits.find_first_not_of("0123456789") != std::string::npos) return false;
  base = path.substr(0, open);
  index = std::stol(digits);
  return true;
}

/// The part of `path` up to its first index at or after `from` ("a.b[3].c" -> "a.b", 3); false: none.
bool firstIndexAfter(const std::string& path, std::size_t from, std::string& base, long& index) {
  const std::size_t open = path.find('[', from);
  if (open == std::string::npos) return false;
  const std::size_t close = path.find(']', open);
  if (close == std::string::npos) return false;
  const std::string digits = path.substr(open + 1, close - open - 1);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return false;
  base = path.substr(0, open);
  index = std::stol(digits);
  return true;
}

}  // namespace

std::string secondsText(std::uint64_t cycle) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", static_cast<double>(cycle) * kTickSeconds);
  return buf;
}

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
  return findInSchema(schema(), full);
}

const std::vector<SchemaField>& Debugger::schema() const {
  if (schema_.empty()) schema_ = s_.schema();
  return schema_;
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

Expression Debugger::parseExpression(const std::string& text) const {
  ExpressionContext c;
  c.resolve = [this](const std::string& p) { return resolve(p); };
  c.name_value = [this](const std::string& full, const std::string& name, double& v) {
    // A number is no name; names only (an enum's, a phase's, true/false/ok).
    if (!name.empty() && (std::isdigit(static_cast<unsigned char>(name[0])) || name[0] == '.')) return false;
    return parseValue(full, name, v);
  };
  return Expression::parse(text, c);
}

bool Debugger::holds(const Expression& e) const {
  double v = 0.0;
  const bool known = e.evaluate(
      [this](const std::string& p, double& x) {
        FieldValue f;
        if (!s_.lookup(p, f)) return false;
        x = f.asDouble();
        return true;
      },
      v);
  return known && v != 0.0 && !std::isnan(v);
}

void Debugger::location() const {
  if (!s_.started()) {
    out_ << "at the start, next cycle " << s_.nextCycle() << "\n";
    return;
  }
  out_ << "cycle " << s_.cycle() << " phase " << s_.kind().phaseName(s_.output().phase);
  if (!s_.outputMatches()) out_ << " (output DIFFERS from the log)";
  out_ << "\n";
}

void Debugger::whereCommand() const {
  if (!s_.started()) {
    out_ << "at the start, next cycle " << s_.nextCycle() << " (t = " << seconds(s_.nextCycle()) << " s)\n";
    return;
  }
  out_ << "cycle " << s_.cycle() << ", t = " << seconds(s_.cycle()) << " s, phase "
       << s_.kind().phaseName(s_.output().phase) << " (index " << s_.output().phase << ")";
  FieldValue sub;
  const std::string sub_path = "out.diag.mission.sub_phase";
  if (s_.lookup(sub_path, sub) && sub.asDouble() != 0.0) out_ << ", sub-phase " << symbol(sub_path, sub);
  out_ << (s_.outputMatches() ? "" : ", output DIFFERS from the log") << "\n";
  out_ << "last stop: " << last_stop_ << "\n";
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

void Debugger::print(const std::string& path, bool full) const {
  if (!s_.started()) {
    throw Error("no cycle has run yet (step or goto first)");
  }
  const std::string resolved = resolve(path);
  FieldValue v;
  if (!resolved.empty() && s_.lookup(resolved, v)) {
    const std::string name = symbol(resolved, v);
    out_ << resolved << " = " << v.text() << (name.empty() ? "" : " (" + name + ")") << "\n";
    return;
  }
  // A prefix: every field under it.
  std::vector<FlatField> under;
  std::string want;
  const std::vector<FlatField> all = s_.flatten();
  for (const char* prefix : kPrefixes) {
    want = prefix + path;
    for (const FlatField& f : all)
      if (f.path.rfind(want + ".", 0) == 0 || f.path.rfind(want + "[", 0) == 0) under.push_back(f);
    if (!under.empty()) break;
  }
  if (under.empty()) {
    if (!resolved.empty())
      throw Error(resolved + " has no value at cycle " + std::to_string(s_.cycle()) +
                  " (its list is shorter at this cycle)");
    throw Error("no field '" + clipEcho(path) + "' (try print in, print out, print state; fields lists the paths)");
  }
  const auto valueText = [&](const FlatField& f) {
    const std::string name = symbol(f.path, f.value);
    return f.value.text() + (name.empty() ? "" : " (" + name + ")");
  };
  // Compact: a scalar array on one line (long ones summarised); of an array of records, the first
  // two elements (the rest counted), unless -full.
  constexpr std::size_t kMaxValues = 8;
  constexpr long kRecordElements = 2;
  std::map<std::string, std::pair<long, std::size_t>> folded;  // array of records -> (elements, fields) not shown
  std::vector<std::string> folded_order;
  std::size_t lines = 0;
  for (std::size_t i = 0; i < under.size();) {
    std::string base, rbase;
    long index = 0, rindex = 0;
    if (!full && firstIndexAfter(under[i].path, want.size(), rbase, rindex) && rindex >= kRecordElements &&
        under[i].path.size() > rbase.size() && under[i].path.find("].", rbase.size()) != std::string::npos) {
      auto& f = folded[rbase];
      if (f.second == 0) folded_order.push_back(rbase);
      f.first = std::max(f.first, rindex - kRecordElements + 1);
      ++f.second;
      ++i;
      continue;
    }
    if (trailingIndex(under[i].path, base, index) && index == 0) {
      std::size_t j = i + 1;
      std::string b2;
      long k = 0;
      while (j < under.size() && trailingIndex(under[j].path, b2, k) && b2 == base && k == static_cast<long>(j - i)) ++j;
      if (j - i > 1) {
        const std::size_t n = j - i;
        out_ << base << " = [";
        const std::size_t shown = full || n <= kMaxValues ? n : kMaxValues - 2;
        for (std::size_t m = 0; m < shown; ++m) out_ << (m ? ", " : "") << valueText(under[i + m]);
        if (shown < n) {
          double lo = under[i].value.asDouble(), hi = lo;
          for (std::size_t m = i; m < j; ++m) {
            lo = std::min(lo, under[m].value.asDouble());
            hi = std::max(hi, under[m].value.asDouble());
          }
          FieldValue a, b;
          a.d = lo;
          b.d = hi;
          out_ << ", ... (" << n << " values, min " << a.text() << ", max " << b.text() << ")";
        }
        out_ << "]\n";
        ++lines;
        i = j;
        continue;
      }
    }
    out_ << under[i].path << " = " << valueText(under[i]) << "\n";
    ++lines;
    ++i;
  }
  for (const std::string& b : folded_order)
    out_ << b << "[" << kRecordElements << "..]: " << folded[b].first << " more elements, " << folded[b].second
         << " fields (print -full " << path << ")\n";
}

void Debugger::fields(const std::string& prefix) const {
  std::string want = prefix;
  for (const Alias& a : kAliases)
    if (want == a.name) want = a.path;
  std::vector<const SchemaField*> rows;
  for (const char* p : kPrefixes) {
    const std::string w = p + want;
    for (const SchemaField& f : schema())
      if (w.empty() || f.path == w || f.path.rfind(w + ".", 0) == 0 || f.path.rfind(w + "[", 0) == 0)
        rows.push_back(&f);
    if (!rows.empty()) break;
  }
  if (rows.empty()) throw Error("no field under '" + clipEcho(prefix) + "' (fields in, fields out, fields state)");
  // Arrays folded, of scalars and of records: "knot[0..9].force_n[0..2]", one row per field.
  struct Row {
    const SchemaField* field;
    std::vector<long> max_index;
  };
  std::vector<Row> folded;
  std::map<std::string, std::size_t> by_key;
  for (const SchemaField* f : rows) {
    std::string key;
    std::vector<long> index;
    for (std::size_t i = 0; i < f->path.size(); ++i) {
      const std::size_t close = f->path[i] == '[' ? f->path.find(']', i) : std::string::npos;
      const std::string digits = close == std::string::npos ? "" : f->path.substr(i + 1, close - i - 1);
      if (!digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos) {
        key += "[#]";
        index.push_back(std::stol(digits));
        i = close;
      } else {
        key += f->path[i];
      }
    }
    const auto it = by_key.find(key);
    if (it == by_key.end()) {
      by_key[key] = folded.size();
      folded.push_back({f, index});
      continue;
    }
    std::vector<long>& m = folded[it->second].max_index;
    for (std::size_t k = 0; k < m.size() && k < index.size(); ++k) m[k] = std::max(m[k], index[k]);
  }
  for (const Row& r : folded) {
    const SchemaField& f = *r.field;
    std::string shown;
    std::size_t k = 0;
    for (std::size_t i = 0; i < f.path.size(); ++i) {
      const std::size_t close = f.path[i] == '[' ? f.path.find(']', i) : std::string::npos;
      const std::string digits = close == std::string::npos ? "" : f.path.substr(i + 1, close - i - 1);
      if (!digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos && k < r.max_index.size()) {
        const long m = r.max_index[k++];
        shown += m > 0 ? "[0.." + std::to_string(m) + "]" : "[0]";
        i = close;
      } else {
        shown += f.path[i];
      }
    }
    out_ << shown << "  " << f.type;
    if (std::string(f.type) == "list") out_ << " (at most " << f.capacity << ")";
    if (const char* unit = unitOf(f.path); *unit) out_ << "  " << unit;
    if (!f.names.empty()) {
      out_ << "  {";
      for (std::int32_t v = 0; v < f.names.count; ++v) out_ << (v ? " " : "") << f.names.name(v);
      out_ << "}";
    } else if (f.path == "out.phase" || missionPhasePath(f.path)) {
      out_ << "  {";
      for (std::size_t p = 0; p < s_.kind().phase_names.size(); ++p) out_ << (p ? " " : "") << s_.kind().phase_names[p];
      out_ << "}";
    }
    out_ << "\n";
  }
}

void Debugger::forget() {
  previous_phase_ = -1;
  for (Breakpoint& b : breaks_) b.was_true = false;
  for (Watch& w : watches_) w.have = false;
}

void Debugger::settle() {
  forget();
  if (s_.started()) observe(false, false, false, false);
}

Debugger::Stop Debugger::observe(bool breaks, bool forward, bool watches, bool print) {
  Stop stop;
  const int phase = s_.output().phase;
  for (Breakpoint& b : breaks_) {
    bool fires = false;
    switch (b.kind) {
      case Breakpoint::Kind::kCycle:
        fires = s_.cycle() == b.cycle;
        break;
      case Breakpoint::Kind::kPhase:
        fires = phase != previous_phase_ && std::find(b.phases.begin(), b.phases.end(), phase) != b.phases.end();
        break;
      case Breakpoint::Kind::kWhen: {
        const bool now = holds(b.expr);
        fires = now && !b.was_true;
        b.was_true = now;
        break;
      }
      case Breakpoint::Kind::kWhile:
        fires = holds(b.expr);
        break;
    }
    if (!breaks || !fires) continue;
    if (forward) {
      ++b.hits;
      if (b.ignore > 0) {
        --b.ignore;
        continue;
      }
    }
    if (!stop.breakpoint) stop.breakpoint = &b;
  }
  previous_phase_ = phase;
  for (Watch& w : watches_) {
    FieldValue v;
    if (!s_.lookup(w.path, v)) continue;
    if (watches && w.have && !v.identical(w.last)) {
      const std::string change =
          "watch " + w.path + ": " + w.last.text() + " -> " + v.text() + " at cycle " + std::to_string(s_.cycle());
      if (stop.watch.empty()) stop.watch = change;
      if (print) out_ << change << "\n";
    }
    w.last = v;
    w.have = true;
  }
  return stop;
}

void Debugger::noteDivergence() {
  if (s_.outputMatches()) return;
  out_ << "cycle " << s_.cycle() << ": the replayed output differs from the log\n";
  if (!diverged_) divergent_cycle_ = s_.cycle();
  diverged_ = true;
}

void Debugger::run(std::uint64_t max_steps, bool stop_at_breaks) {
  std::uint64_t n = 0;
  while (n < max_steps) {
    if (!s_.step()) {
      if (s_.log().empty())
        out_ << "end of the log: it holds no readable cycle\n";
      else
        out_ << "end of the log after cycle " << s_.log().lastCycle() << "\n";
      last_stop_ = "the end of the log";
      return;
    }
    ++n;
    if (!s_.outputMatches()) {
      noteDivergence();
      if (stop_at_breaks) {
        last_stop_ = "the replayed output differs from the log at cycle " + std::to_string(s_.cycle());
        break;
      }
    }
    const Stop stop = observe(stop_at_breaks, true, true, true);
    if (!stop_at_breaks) continue;
    if (const Breakpoint* b = stop.breakpoint) {
      out_ << "stopped at breakpoint " << b->id << ": " << b->text;
      if (b->kind == Breakpoint::Kind::kPhase) out_ << " (index " << s_.output().phase << ")";
      out_ << "\n";
      last_stop_ = "breakpoint " + std::to_string(b->id) + ": " + b->text;
      break;
    }
    if (!stop.watch.empty()) {
      last_stop_ = stop.watch;
      break;
    }
  }
  if (!stop_at_breaks) last_stop_ = "step " + std::to_string(n);
  location();
}

bool Debugger::scanBack(std::uint64_t hi, const std::function<bool(bool)>& fires, std::uint64_t& found) {
  const std::uint64_t first = s_.log().firstCycle();
  while (true) {
    // From the snapshot before hi - 1, so the segment has two cycles at least: its first cycle
    // only primes the comparison with the cycle before (the segment before checks it).
    s_.rewindTo(hi > first ? hi - 1 : first);
    const std::uint64_t start = s_.nextCycle();
    forget();
    bool any = false;
    while (s_.nextCycle() <= hi && s_.step()) {
      const bool checked = s_.cycle() > start || start == first;
      if (fires(checked) && checked) {
        found = s_.cycle();
        any = true;
      }
    }
    if (any) return true;
    if (start == first) return false;
    hi = start;
  }
}

void Debugger::reverseStep(std::uint64_t n) {
  if (!s_.started()) throw Error("no cycle has run yet: there is nothing before it");
  const std::uint64_t first = s_.log().firstCycle();
  if (n == 0) throw Error("reverse-step N: N is at least 1");
  if (s_.cycle() - first < n)
    throw Error("reverse-step " + std::to_string(n) + ": cycle " + std::to_string(s_.cycle()) + " has only " +
                std::to_string(s_.cycle() - first) + " cycles before it in the log");
  const std::uint64_t target = s_.cycle() - n;
  const std::uint64_t before = s_.cyclesExecuted();
  const std::string how = s_.gotoCycle(target);
  settle();
  out_ << "back at cycle " << target << " (t = " << seconds(target) << " s) " << how << " ("
       << s_.cyclesExecuted() - before << " cycles re-executed)\n";
  last_stop_ = "reverse-step " + std::to_string(n);
  noteDivergence();
  location();
}

void Debugger::reverseContinue() {
  if (!s_.started()) throw Error("no cycle has run yet: there is nothing before it");
  const std::uint64_t first = s_.log().firstCycle();
  const std::uint64_t from = s_.cycle();
  if (from == first) throw Error("at the log's first cycle " + std::to_string(first) + ": there is nothing before it");
  const std::uint64_t before = s_.cyclesExecuted();
  std::uint64_t found = 0;
  std::string why;
  const bool any = scanBack(from - 1, [&](bool checked) {
    const Stop st = observe(checked, false, checked, false);
    if (checked && st.any())
      why = st.breakpoint ? "breakpoint " + std::to_string(st.breakpoint->id) + ": " + st.breakpoint->text : st.watch;
    return st.any();
  }, found);
  const std::uint64_t target = any ? found : first;
  const std::string how = s_.gotoCycle(target);
  settle();
  const std::uint64_t cost = s_.cyclesExecuted() - before;
  if (any) {
    out_ << "stopped going back at " << why << " (cycle " << target << ", t = " << seconds(target) << " s; " << cost
         << " cycles re-executed)\n";
    last_stop_ = why + " (reverse-continue)";
  } else {
    out_ << "no breakpoint fires and no watched value changes before cycle " << from << ": at the first cycle "
         << first << " (" << cost << " cycles re-executed)\n";
    last_stop_ = "the log's first cycle (reverse-continue)";
  }
  noteDivergence();
  location();
}

void Debugger::reverseFinish() {
  if (!s_.started()) throw Error("no cycle has run yet: there is nothing before it");
  const int phase = s_.output().phase;
  const std::uint64_t from = s_.cycle();
  const std::uint64_t before = s_.cyclesExecuted();
  int prev = -1;
  std::uint64_t found = s_.log().firstCycle();
  scanBack(from, [&](bool checked) {
    const int now = s_.output().phase;
    const bool starts = checked && now == phase && prev != phase;
    prev = now;
    return starts;
  }, found);
  const std::string how = s_.gotoCycle(found);
  settle();
  out_ << "at the start of phase " << s_.kind().phaseName(phase) << ": cycle " << found << " (t = " << seconds(found)
       << " s; " << s_.cyclesExecuted() - before << " cycles re-executed)\n";
  last_stop_ = "the start of phase " + s_.kind().phaseName(phase) + " (reverse-finish)";
  noteDivergence();
  location();
}

std::uint64_t Debugger::parseCycle(const std::string& t, const std::string& usage) const {
  std::uint64_t n = 0;
  if (t.size() > 1 && t.back() == 's') {
    const std::string num = t.substr(0, t.size() - 1);
    char* end = nullptr;
    const double sec = std::strtod(num.c_str(), &end);
    if (*end != '\0' || !(sec >= 0.0) || !std::isfinite(sec) || sec > 1e12)
      throw Error(usage + ": '" + clipEcho(t) + "' is not a time in seconds (6.359s)");
    n = static_cast<std::uint64_t>(std::llround(sec / kTickSeconds));
  } else {
    n = parseU64(t, usage);
  }
  if (!s_.log().hasCycle(n))
    throw Error(usage.substr(0, usage.find(" N")) + " " + t + ": not in the log (" + cycleRange() + ")" +
                (s_.log().empty() ? std::string()
                                  : ", times " + seconds(s_.log().firstCycle()) + ".." + seconds(s_.log().lastCycle()) + " s"));
  return n;
}

void Debugger::gotoCommand(const std::vector<std::string>& w) {
  if (w.size() >= 3 && w[1] == "phase") {
    std::string name = w[2];
    for (std::size_t i = 3; i < w.size(); ++i) name += " " + w[i];
    const int index = s_.kind().phaseNumber(name);
    if (index < 0) throw Error("unknown phase '" + clipEcho(name) + "' (help lists the phases)");
    // The first cycle of the phase's first run: replayed from the start (the log keeps no phase index).
    const std::uint64_t before = s_.cyclesExecuted();
    s_.rewindTo(s_.log().firstCycle());
    bool at = false;
    while (s_.step())
      if (s_.output().phase == index) {
        at = true;
        break;
      }
    settle();
    if (!at) {
      out_ << "phase " << name << " never runs in this log\n";
      location();
      throw Error("goto phase " + clipEcho(name) + ": the phase never runs in this log");
    }
    out_ << "reached cycle " << s_.cycle() << " (t = " << seconds(s_.cycle()) << " s), the first of phase " << name
         << " (" << s_.cyclesExecuted() - before << " cycles re-executed)\n";
    last_stop_ = "goto phase " + name;
    noteDivergence();
    location();
    return;
  }
  if (w.size() != 2) throw Error("goto N | goto SECONDSs | goto phase NAME");
  const std::uint64_t n = parseCycle(w[1], "goto N");
  const std::string how = s_.gotoCycle(n);
  out_ << "reached cycle " << n << " " << how << "\n";
  noteDivergence();
  settle();
  last_stop_ = "goto " + w[1];
  location();
}

void Debugger::trace(const std::vector<std::string>& w) {
  const char* const usage = "trace PATH... [--from C|Ts] [--to C|Ts] --csv FILE";
  std::vector<std::string> paths;
  std::string csv;
  const RunLogReader& log = s_.log();
  if (log.empty()) throw Error("trace: the log holds no readable cycle");
  std::uint64_t from = log.firstCycle(), to = log.lastCycle();
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (w[i] == "--from" || w[i] == "--to" || w[i] == "--csv") {
      if (i + 1 >= w.size()) throw Error(std::string(usage) + ": " + w[i] + " needs a value");
      const std::string& v = w[++i];
      if (w[i - 1] == "--csv") csv = v;
      else if (w[i - 1] == "--from") from = parseCycle(v, "trace --from");
      else to = parseCycle(v, "trace --to");
      continue;
    }
    const std::string full = resolve(w[i]);
    if (full.empty()) throw Error("no field '" + clipEcho(w[i]) + "' (fields lists the paths)");
    paths.push_back(full);
  }
  if (paths.empty() || csv.empty()) throw Error(usage);
  if (from > to) throw Error("trace: --from " + std::to_string(from) + " is after --to " + std::to_string(to));
  // The project's one writer of a single file (FILE.partial renamed onto FILE; never the log).
  AtomicFile f(csv, {s_.log().path()}, "trace --csv ");
  const std::uint64_t before = s_.cyclesExecuted();
  const std::uint64_t rows = traceTo(paths, from, to, f.stream());
  f.commit();
  out_ << "traced " << paths.size() << " paths over " << rows << " cycles (" << from << ".." << s_.cycle() << ") to "
       << csv << " (" << s_.cyclesExecuted() - before << " cycles executed)\n";
  location();
}

std::uint64_t Debugger::traceTo(const std::vector<std::string>& paths, std::uint64_t from, std::uint64_t to,
                                std::ostream& csv) {
  std::vector<std::string> full;
  for (const std::string& p : paths) {
    full.push_back(resolve(p));
    if (full.back().empty()) throw Error("no field '" + clipEcho(p) + "' (fields lists the paths)");
  }
  csv << "cycle,time_s";
  for (const std::string& p : full) csv << "," << p;
  csv << "\n";
  std::uint64_t rows = 0;
  s_.gotoCycle(from);
  while (s_.started()) {
    csv << s_.cycle() << "," << seconds(s_.cycle());
    for (const std::string& p : full) {
      FieldValue v;
      csv << "," << (s_.lookup(p, v) ? v.text() : std::string());  // empty: no value at this cycle
    }
    csv << "\n";
    ++rows;
    noteDivergence();
    if (s_.cycle() >= to || !s_.step()) break;
  }
  settle();
  last_stop_ = "trace";
  return rows;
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
  location();
  infoBreakpoints();
}

void Debugger::infoBreakpoints() const {
  for (const Breakpoint& b : breaks_) {
    out_ << "breakpoint " << b.id << ": " << b.text;
    const char* how = b.kind == Breakpoint::Kind::kWhen    ? "edge: the cycle it becomes true"
                      : b.kind == Breakpoint::Kind::kWhile ? "level: every cycle it holds"
                      : b.kind == Breakpoint::Kind::kPhase ? "when the phase becomes it"
                                                           : "after the cycle";
    out_ << " (" << how << "), hit " << b.hits << (b.hits == 1 ? " time" : " times");
    if (b.ignore) out_ << ", the next " << b.ignore << " hits ignored";
    out_ << "\n";
  }
  for (const Watch& w : watches_)
    out_ << "watch " << w.path << (w.have ? " = " + w.last.text() : std::string()) << "\n";
  if (breaks_.empty() && watches_.empty()) out_ << "no breakpoints or watches\n";
}

void Debugger::help() const {
  out_ << "commands:\n"
          "  step [N]              run N cycles (default 1)\n"
          "  continue              run to a breakpoint, a watched change or the end\n"
          "  reverse-step [N]      go back N cycles (re-executes from the snapshot before)\n"
          "  reverse-continue      go back to the latest breakpoint hit or watched change\n"
          "  reverse-finish        go back to the first cycle of this phase\n"
          "  break cycle N         stop after cycle N\n"
          "  break phase NAME      stop when the phase becomes NAME (at every phase of that name) or\n"
          "                        index N (";
  for (std::size_t i = 0; i < s_.kind().phase_names.size(); ++i) out_ << (i ? " " : "") << s_.kind().phase_names[i];
  out_ << ")\n"
          "  break when EXPR       stop on the cycle EXPR becomes true (edge)\n"
          "  break while EXPR      stop on every cycle EXPR holds (level)\n"
          "                        EXPR: paths, numbers, names of a field's enum or phases, true/false/ok,\n"
          "                        && || ! < <= > >= == != + - * / abs() ( ):\n"
          "                        base.pitch > 0.3 && abs(truth.base.rpy_rad[0]) < 0.1 || mpc.status != ok\n"
          "  ignore N COUNT        let breakpoint N pass its next COUNT hits\n"
          "  delete N              remove breakpoint N\n"
          "  goto N | Ts | phase NAME   a cycle, a time (6.359s), the first cycle of a phase\n"
          "  print [-full] PATH    a field or all fields under a prefix (in, out, state, truth)\n"
          "  fields [PREFIX]       the paths with their types, units and value names\n"
          "  watch PATH            report PATH's changes; continue and reverse-continue stop on them\n"
          "  trace PATH... [--from C|Ts] [--to C|Ts] --csv FILE   the paths at every cycle, to CSV\n"
          "  where                 cycle, time, phase, sub-phase, why the last stop\n"
          "  info [breakpoints]    log, position, breakpoints, watches\n"
          "  help, quit\n"
          "paths: in.imu.gyro_radps[1], out.diag.arm.replies_missed, state.arm.state, truth.base.rpy_rad[1];\n"
          "aliases base.pitch, base.x/y/z, base.roll/yaw (the truth), est.x/y/z, est.pitch (the estimate),\n"
          "mpc.status, phase, tick; or a suffix (arm.replies_missed)\n";
}

void Debugger::addBreakpoint(const std::string& spec) {
  std::vector<std::string> w = words(spec);
  const char* const usage = "break cycle N | break phase NAME | break when EXPR | break while EXPR";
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
  } else if (w[0] == "when" || w[0] == "while") {
    b.kind = w[0] == "when" ? Breakpoint::Kind::kWhen : Breakpoint::Kind::kWhile;
    // The expression's text as given (the columns of its errors count from its first character).
    const std::size_t at = spec.find(w[0]) + w[0].size();
    const std::size_t begin = spec.find_first_not_of(" \t", at);
    b.expr = parseExpression(begin == std::string::npos ? std::string() : spec.substr(begin));
    b.text = (b.kind == Breakpoint::Kind::kWhile ? "while " : "") + b.expr.text();
    // Edge: an expression that holds already has not become true (it fires after it falls and rises).
    b.was_true = s_.started() && holds(b.expr);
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

std::vector<std::string> Debugger::complete(const std::string& text, bool first_word) const {
  std::vector<std::string> out;
  const auto add = [&](const std::string& c) {
    if (c.rfind(text, 0) == 0 && std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  };
  if (first_word) {
    for (const char* c : kCommands) add(c);
    std::sort(out.begin(), out.end());
    return out;
  }
  for (const char* w : {"cycle", "phase", "when", "while", "breakpoints", "-full", "--from", "--to", "--csv"}) add(w);
  for (const Alias& a : kAliases) add(a.name);
  for (const std::string& p : s_.kind().phase_names) add(p);
  // Paths: the schema's, a list's element as [0]; completed one component at a time.
  for (const SchemaField& f : schema()) {
    std::string p = f.path;
    for (std::size_t star; (star = p.find("[*]")) != std::string::npos;) p.replace(star, 3, "[0]");
    if (p.rfind(text, 0) != 0) continue;
    const std::size_t next = p.find_first_of(".[", text.size() + (text.size() < p.size() && p[text.size()] == '.' ? 1 : 0));
    add(next == std::string::npos ? p : p.substr(0, next + 1));
    // An array's name alone too (print shows it whole): "rpy_rad" beside "rpy_rad[".
    if (next != std::string::npos && p[next] == '[') add(p.substr(0, next));
  }
  for (const char* prefix : {"in.", "out.", "state."}) add(prefix);
  std::sort(out.begin(), out.end());
  return out;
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
  } else if (c == "reverse-step" || c == "rs") {
    if (w.size() > 2) throw Error("reverse-step [N]");
    reverseStep(w.size() > 1 ? parseU64(w[1], "reverse-step N") : 1);
  } else if (c == "reverse-continue" || c == "rc") {
    if (w.size() != 1) throw Error("reverse-continue takes no argument");
    reverseContinue();
  } else if (c == "reverse-finish" || c == "rf") {
    if (w.size() != 1) throw Error("reverse-finish takes no argument");
    reverseFinish();
  } else if (c == "break" || c == "b") {
    std::string spec;
    for (std::size_t i = 1; i < w.size(); ++i) spec += (i > 1 ? " " : "") + w[i];
    addBreakpoint(spec);
  } else if (c == "ignore") {
    if (w.size() != 3) throw Error("ignore N COUNT");
    const std::uint64_t id = parseU64(w[1], "ignore N COUNT");
    for (Breakpoint& b : breaks_)
      if (static_cast<std::uint64_t>(b.id) == id) {
        b.ignore = parseU64(w[2], "ignore N COUNT");
        out_ << "breakpoint " << id << ": the next " << b.ignore << " hits are ignored\n";
        return;
      }
    throw Error("no breakpoint " + clipEcho(w[1]));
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
    gotoCommand(w);
  } else if (c == "print" || c == "p") {
    const bool full = w.size() == 3 && w[1] == "-full";
    if (w.size() != 2 && !full) throw Error("print [-full] PATH");
    print(w.back(), full);
  } else if (c == "fields") {
    if (w.size() > 2) throw Error("fields [PREFIX]");
    fields(w.size() == 2 ? w[1] : std::string());
  } else if (c == "trace") {
    trace(w);
  } else if (c == "where") {
    if (w.size() != 1) throw Error("where takes no argument");
    whereCommand();
  } else if (c == "watch" || c == "w") {
    if (w.size() != 2) throw Error("watch PATH");
    const std::string full = resolve(w[1]);
    if (full.empty()) throw Error("no field '" + clipEcho(w[1]) + "' (print in, print out, print state list them)");
    Watch x;
    x.path = full;
    x.have = s_.started() && s_.lookup(full, x.last);
    watches_.push_back(x);
    out_ << "watching " << full << (x.have ? " = " + x.last.text() : std::string(" (no value at this cycle)")) << "\n";
  } else if (c == "info" || c == "i") {
    if (w.size() == 2 && (w[1] == "breakpoints" || w[1] == "b" || w[1] == "break" || w[1] == "watch"))
      infoBreakpoints();
    else if (w.size() == 1)
      info();
    else
      throw Error("info [breakpoints]");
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
    // `break when/while`: the expression keeps its spaces (its error columns count in it).
    if ((w[0] == "break" || w[0] == "b") && w.size() >= 2 && (w[1] == "when" || w[1] == "while")) {
      const std::size_t at = line.find(w[0]) + w[0].size();
      addBreakpoint(line.substr(line.find_first_not_of(" \t", at)));
    } else {
      dispatch(w);
    }
  } catch (const std::exception& e) {
    last_failed_ = true;
    last_error_ = e.what();
    ++errors_;
    out_ << "error: " << e.what() << "\n";
  }
  return true;
}

}  // namespace locoman::replay
