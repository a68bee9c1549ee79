#include "locoman/replay/replay_session.hpp"

#include <algorithm>
#include <cfloat>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <unordered_set>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"

namespace locoman::replay {

bool LogBackend::read(std::uint64_t tick, CycleInput& in) {
  if (!log_.hasCycle(tick)) return false;
  log_.input(tick, in);
  tick_ = tick;
  return true;
}

void LogBackend::readTruth(SimTruth& truth) { log_.truth(tick_, truth); }

ReplaySession::ReplaySession(const RunLogReader& log, const ControllerRegistry& registry)
    : ReplaySession(log, registry, log.header()) {}

ReplaySession::ReplaySession(const RunLogReader& log, const ControllerRegistry& registry, const LogHeader& header)
    : log_(log), header_(header), kind_(registry.get(header.controller)), backend_(log) {
  scratch_.assign(maxEncodedOutputBytes(), 0);
  rebuild(log_.firstCycle());
}

void ReplaySession::rebuild(std::uint64_t first_cycle) {
  loop_.reset();
  built_ = kind_.build(header_);
  if (!built_.phase_names.empty()) kind_.phase_names = built_.phase_names;
  LoopOptions o;
  o.first_tick = first_cycle;
  loop_ = std::make_unique<CycleLoop>(backend_, *built_.controller, o);
  started_ = false;
  matches_ = true;
}

bool ReplaySession::step() {
  if (!loop_->stepOnce()) return false;
  cycle_ = loop_->lastInput().tick;
  started_ = true;
  ++cycles_executed_;
  const std::size_t n = encodeOutput(loop_->lastOutput(), scratch_.data(), scratch_.size());
  matches_ = hashBytes(scratch_.data(), n) == log_.outputHash(cycle_);
  return true;
}

std::string ReplaySession::gotoCycle(std::uint64_t cycle) {
  const std::string how = rewindTo(cycle);
  while (nextCycle() <= cycle)
    if (!step()) break;
  return how;
}

std::string ReplaySession::rewindTo(std::uint64_t cycle) {
  if (!log_.hasCycle(cycle))
    throw Error("cycle " + std::to_string(cycle) + " is not in the log (" +
                (log_.empty()
                     ? std::string("it holds no readable cycle")
                     : "cycles " + std::to_string(log_.firstCycle()) + ".." + std::to_string(log_.lastCycle())) +
                ")");
  // The records of `cycle` come from stepping it, so start after a snapshot before it. A snapshot
  // that does not load (a damaged block found on reading it) is passed over for the one before it.
  std::string how = "from the first cycle";
  std::string passed_over;
  bool loaded = false;
  std::uint64_t before = cycle - 1, snap = 0;
  while (state() && cycle > log_.firstCycle() && log_.nearestSnapshot(before, snap)) {
    rebuild(snap + 1);
    try {
      log_.loadSnapshot(snap, *built_.snapshotable);
      how = "from the snapshot after cycle " + std::to_string(snap);
      loaded = true;
      break;
    } catch (const Error& e) {
      passed_over += std::string(passed_over.empty() ? "" : "; ") + e.what();
    }
    if (snap == 0) break;
    before = snap - 1;
  }
  if (!loaded) rebuild(log_.firstCycle());
  if (!passed_over.empty()) how += " (passed over: " + passed_over + ")";
  return how;
}

std::vector<FlatField> ReplaySession::flatten() const {
  std::vector<FlatField> v = flattenInput(input());
  std::vector<FlatField> o = flattenOutput(output());
  v.insert(v.end(), o.begin(), o.end());
  std::vector<FlatField> t = flattenTruth(truth());
  v.insert(v.end(), t.begin(), t.end());
  if (state()) {
    std::vector<FlatField> s = flattenState(*state());
    v.insert(v.end(), s.begin(), s.end());
  }
  return v;
}

bool ReplaySession::lookup(const std::string& path, FieldValue& value) const {
  if (path.rfind("in.", 0) == 0) {
    FieldFinder f("in", path);
    visit(f, asMutable(input()));
    if (f.found()) value = f.value();
    return f.found();
  }
  if (path.rfind("truth.", 0) == 0) {
    FieldFinder f("truth", path);
    visit(f, asMutable(truth()));
    if (f.found()) value = f.value();
    return f.found();
  }
  if (path.rfind("out.", 0) == 0) {
    FieldFinder f("out", path);
    visit(f, asMutable(output()));
    if (f.found()) value = f.value();
    return f.found();
  }
  if (path.rfind("state.", 0) == 0 && state()) {
    FieldFinder f("state", path);
    state()->visitState(f);
    if (f.found()) value = f.value();
    return f.found();
  }
  return false;
}

namespace {

/// Adds the paths of `more` that `into` lacks, each after the path it follows in `more`.
void mergeSchema(std::vector<SchemaField>& into, const std::vector<SchemaField>& more) {
  std::unordered_set<std::string> have;
  for (const SchemaField& f : into) have.insert(f.path);
  std::size_t pos = 0;
  for (const SchemaField& f : more) {
    if (have.count(f.path)) {
      while (pos < into.size() && into[pos].path != f.path) ++pos;
      if (pos < into.size()) ++pos;
      else pos = into.size();
      continue;
    }
    into.insert(into.begin() + static_cast<std::ptrdiff_t>(std::min(pos, into.size())), f);
    have.insert(f.path);
    ++pos;
  }
}

}  // namespace

std::vector<SchemaField> ReplaySession::stateSchemaOverSnapshots() const {
  if (!state()) return {};
  std::vector<SchemaField> schema = stateSchema(*state());
  BuiltController other = kind_.build(header_);
  if (!other.snapshotable) return schema;
  for (const std::uint64_t snap : log_.snapshotCycles()) {
    try {
      log_.loadSnapshot(snap, *other.snapshotable);
    } catch (const Error&) {
      continue;  // a damaged snapshot: the others still say what the state can hold
    }
    mergeSchema(schema, stateSchema(*other.snapshotable));
  }
  return schema;
}

std::vector<SchemaField> ReplaySession::schema() const {
  std::vector<SchemaField> all = inputSchema();
  const std::vector<SchemaField> o = outputSchema();
  all.insert(all.end(), o.begin(), o.end());
  const std::vector<SchemaField> t = truthSchema();
  all.insert(all.end(), t.begin(), t.end());
  const std::vector<SchemaField> st = stateSchemaOverSnapshots();
  all.insert(all.end(), st.begin(), st.end());
  return all;
}

// --- what-if

LogHeader headerWithOverrides(const LogHeader& header, const std::vector<ConfigOverride>& overrides) {
  LogHeader h = header;
  std::vector<std::string> roles;
  for (const LogConfigFile& f : h.files) roles.push_back(f.role);
  std::vector<std::string> params;
  for (const auto& p : h.params) params.push_back(p.first);
  for (const ConfigOverride& o : overrides)
    if (std::find(params.begin(), params.end(), o.path) != params.end()) h.setParam(o.path, o.value);
  std::vector<std::string> taken = roles;
  taken.insert(taken.end(), params.begin(), params.end());
  const std::vector<ConfigOverride> rest = overridesNotUnder(overrides, taken);
  std::vector<ConfigOverride> to_mission;
  for (const ConfigOverride& o : rest)
    if (std::find(params.begin(), params.end(), o.path) == params.end()) to_mission.push_back(o);
  for (LogConfigFile& f : h.files) {
    std::vector<ConfigOverride> mine = overridesUnder(overrides, f.role);
    if (f.role == "mission") mine.insert(mine.end(), to_mission.begin(), to_mission.end());
    if (mine.empty()) continue;
    f.text = ConfigNode::textWithOverrides(f.text, f.name(), mine);
  }
  if (!to_mission.empty() && !h.hasFile("mission")) {
    std::string known;
    for (const std::string& r : taken) known += (known.empty() ? "" : ", ") + r;
    throw Error(to_mission.front().text() + ": no config of this log is named '" +
                to_mission.front().path.substr(0, to_mission.front().path.find('.')) + "' (it has: " + known + ")");
  }
  return h;
}

WhatIfReport whatIf(const RunLogReader& log, const ControllerRegistry& registry, const LogHeader& changed,
                    std::uint64_t from) {
  WhatIfReport r;
  if (log.empty()) return r;
  ReplaySession s(log, registry, changed);
  if (from > log.firstCycle()) s.rewindTo(from);
  while (s.step()) {
    ++r.cycles;
    if (s.outputMatches()) continue;
    r.identical = false;
    r.divergent_cycle = s.cycle();
    // The recorded output in full: logged, else the unchanged controller's replay of that cycle.
    CycleOutput recorded;
    if (!log.fullOutput(s.cycle(), recorded)) {
      ReplaySession original(log, registry);
      original.gotoCycle(s.cycle());
      recorded = original.output();
    }
    r.phase = recorded.phase;
    r.fields = differences(flattenOutput(recorded), flattenOutput(s.output()));
    return r;
  }
  return r;
}

// --- verify

VerifyReport verifyLog(const RunLogReader& log, const ControllerRegistry& registry) {
  VerifyReport r;
  if (log.empty()) return r;
  ReplaySession s(log, registry);
  while (s.step()) {
    ++r.cycles;
    if (s.outputMatches()) continue;
    r.identical = false;
    r.divergent_cycle = s.cycle();
    // The fields: here if the full output is logged, else at the next cycle that has it.
    CycleOutput logged;
    r.divergent_full = log.fullOutput(s.cycle(), logged);
    bool full = r.divergent_full;
    while (true) {
      if (full) {
        r.fields = differences(flattenOutput(logged), flattenOutput(s.output()));
        r.has_fields_cycle = true;
        r.fields_cycle = s.cycle();
        break;
      }
      if (!s.step()) break;
      full = log.fullOutput(s.cycle(), logged);
    }
    r.cycles = r.divergent_cycle - log.firstCycle() + 1;
    return r;
  }
  return r;
}

// --- diff

namespace {

/// The shortest text that reads back as `v`.
std::string numberText(double v) {
  char buf[32];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

/// Stands for a list element that is text (not a number): such elements are not compared.
constexpr const char* kUncomparedText = "(text in a list)";

/// Every value of a YAML tree by its key path ("gains.kp", "phases[2].name"), in file order.
void flattenConfig(const ConfigNode& n, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  if (n.isMap()) {
    const std::vector<std::string> keys = n.keys();
    if (keys.empty()) out.emplace_back(prefix, "{}");
    for (const std::string& k : keys) {
      const std::string p = prefix.empty() ? k : prefix + "." + k;
      std::optional<ConfigNode> nested;
      try {
        nested.emplace(n.child(k));
      } catch (const Error&) {  // a scalar
      }
      if (nested) {
        flattenConfig(*nested, p, out);
        continue;
      }
      try {
        out.emplace_back(p, n.getString(k));
      } catch (const Error&) {
        out.emplace_back(p, "null");
      }
    }
  } else if (n.isSequence()) {
    const std::vector<ConfigNode> items = n.elements();
    if (items.empty()) out.emplace_back(prefix, "[]");
    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string p = prefix + "[" + std::to_string(i) + "]";
      if (items[i].isMap() || items[i].isSequence()) {
        flattenConfig(items[i], p, out);
        continue;
      }
      try {
        out.emplace_back(p, numberText(items[i].asDouble(-DBL_MAX, DBL_MAX)));
      } catch (const Error&) {  // ConfigNode gives a list element's text only as a number
        out.emplace_back(p, kUncomparedText);
      }
    }
  }
}

/// "config 'ROLE' differs (PATH_A vs PATH_B): key 'K': A x, B y", one line per key whose value differs.
void configDifferences(const LogConfigFile& a, const LogConfigFile& b, std::vector<std::string>& out) {
  const std::string head = "config '" + a.role + "' differs (" + a.path + " vs " + b.path + ")";
  std::vector<std::pair<std::string, std::string>> va, vb;
  try {
    flattenConfig(ConfigNode::loadString(a.text, a.name()), "", va);
    flattenConfig(ConfigNode::loadString(b.text, b.name()), "", vb);
  } catch (const Error& e) {
    out.push_back(head + ": the texts differ (not compared key by key: " + e.what() + ")");
    return;
  }
  std::map<std::string, std::string> in_b(vb.begin(), vb.end());
  std::map<std::string, bool> in_a;
  std::vector<std::string> keys;
  for (const auto& [key, value] : va) {
    in_a[key] = true;
    const auto it = in_b.find(key);
    if (it == in_b.end()) keys.push_back("key '" + key + "': A " + value + ", B (absent)");
    else if (it->second != value) keys.push_back("key '" + key + "': A " + value + ", B " + it->second);
  }
  for (const auto& [key, value] : vb)
    if (!in_a.count(key)) keys.push_back("key '" + key + "': A (absent), B " + value);
  if (keys.empty()) {
    bool uncompared = false;
    for (const auto& kv : va) uncompared = uncompared || kv.second == kUncomparedText;
    out.push_back(head + (uncompared ? ": no number or key differs; texts inside lists are not compared one by one"
                                     : " in its text only (comments or layout): every key has the same value"));
    return;
  }
  constexpr std::size_t kMaxKeys = 20;
  for (std::size_t i = 0; i < keys.size() && i < kMaxKeys; ++i) out.push_back(head + ": " + keys[i]);
  if (keys.size() > kMaxKeys)
    out.push_back(head + ": and " + std::to_string(keys.size() - kMaxKeys) + " more keys");
}

void headerDifferences(const LogHeader& a, const LogHeader& b, std::vector<std::string>& out) {
  if (a.controller != b.controller) out.push_back("controller: " + a.controller + " vs " + b.controller);
  for (const auto& f : a.files) {
    if (!b.hasFile(f.role)) out.push_back("config '" + f.role + "' only in A");
    else if (b.file(f.role).text != f.text) configDifferences(f, b.file(f.role), out);
  }
  for (const auto& f : b.files)
    if (!a.hasFile(f.role)) out.push_back("config '" + f.role + "' only in B");
  for (const auto& p : a.params)
    if (b.param(p.first, "\x01") != p.second) out.push_back("parameter '" + p.first + "': " + p.second + " vs " + b.param(p.first, "-"));
  for (const auto& p : b.params)
    if (a.param(p.first, "\x01") == "\x01") out.push_back("parameter '" + p.first + "' only in B");
}

}  // namespace

LogDiff diffLogs(const RunLogReader& a, const RunLogReader& b, const ControllerRegistry* registry) {
  LogDiff d;
  headerDifferences(a.header(), b.header(), d.config_differences);
  if (a.empty() || b.empty()) {
    d.identical = a.empty() && b.empty();
    d.what = "length";
    d.note = std::string(a.empty() ? "A" : "B") + " has no cycles";
    return d;
  }
  if (a.firstCycle() != b.firstCycle()) {
    d.identical = false;
    d.what = "length";
    d.cycle = std::min(a.firstCycle(), b.firstCycle());
    d.note = "A starts at cycle " + std::to_string(a.firstCycle()) + ", B at " + std::to_string(b.firstCycle());
    return d;
  }
  CycleInput ia, ib;
  for (std::uint64_t c = a.firstCycle(); a.hasCycle(c) && b.hasCycle(c); ++c) {
    a.input(c, ia);
    b.input(c, ib);
    std::vector<FieldDifference> in_diff = differences(flattenInput(ia), flattenInput(ib));
    if (!in_diff.empty()) {
      d.identical = false;
      d.cycle = c;
      d.what = "input";
      d.fields = std::move(in_diff);
      return d;
    }
    if (a.outputHash(c) == b.outputHash(c)) continue;
    d.identical = false;
    d.cycle = c;
    d.what = "output";
    CycleOutput oa, ob;
    const bool fa = a.fullOutput(c, oa), fb = b.fullOutput(c, ob);
    const auto held = [](bool full) { return full ? "the full output record" : "only the output's hash"; };
    const std::string records = "A logs " + std::string(held(fa)) + ", B logs " + held(fb) + " at cycle " + std::to_string(c);
    if (fa && fb) {
      d.fields = differences(flattenOutput(oa), flattenOutput(ob));
      if (d.fields.empty())
        d.note = "the logged output hashes differ, but every field of the two full output records is equal (" +
                 records + ")";
      return d;
    }
    if (!registry) {
      d.note = "the logged output hashes differ; " + records + ", and the outputs are not rebuilt (no controllers given)";
      return d;
    }
    ReplaySession sa(a, *registry), sb(b, *registry);
    sa.gotoCycle(c);
    sb.gotoCycle(c);
    d.fields = differences(flattenOutput(fa ? oa : sa.output()), flattenOutput(fb ? ob : sb.output()));
    d.note = d.fields.empty() ? "the logged output hashes differ, but the outputs rebuilt by replaying both logs are "
                                "equal in every field (" + records + ")"
                              : "outputs rebuilt by replaying both logs; " + records;
    if (!sa.outputMatches() || !sb.outputMatches())
      d.note += std::string("; warning: the replay of ") +
                (!sa.outputMatches() && !sb.outputMatches() ? "both logs does" : !sa.outputMatches() ? "A does" : "B does") +
                " not reproduce its own logged hash here: run replay --verify";
    return d;
  }
  if (a.cycleCount() != b.cycleCount()) {
    d.identical = false;
    d.what = "length";
    d.cycle = std::min(a.lastCycle(), b.lastCycle()) + 1;
    d.note = "A ends after cycle " + std::to_string(a.lastCycle()) + ", B after cycle " + std::to_string(b.lastCycle());
  }
  return d;
}

}  // namespace locoman::replay
