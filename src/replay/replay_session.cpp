#include "locoman/replay/replay_session.hpp"

#include "locoman/core/error.hpp"

namespace locoman::replay {

bool LogBackend::read(std::uint64_t tick, CycleInput& in) {
  if (!log_.hasCycle(tick)) return false;
  log_.input(tick, in);
  return true;
}

ReplaySession::ReplaySession(const RunLogReader& log, const ControllerRegistry& registry)
    : log_(log), kind_(registry.get(log.header().controller)), backend_(log) {
  scratch_.assign(maxEncodedOutputBytes(), 0);
  rebuild(log_.firstCycle());
}

void ReplaySession::rebuild(std::uint64_t first_cycle) {
  loop_.reset();
  built_ = kind_.build(log_.header());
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
  const std::size_t n = encodeOutput(loop_->lastOutput(), scratch_.data(), scratch_.size());
  matches_ = hashBytes(scratch_.data(), n) == log_.outputHash(cycle_);
  return true;
}

std::string ReplaySession::gotoCycle(std::uint64_t cycle) {
  if (!log_.hasCycle(cycle))
    throw Error("cycle " + std::to_string(cycle) + " is not in the log (" +
                (log_.empty()
                     ? std::string("it holds no readable cycle")
                     : "cycles " + std::to_string(log_.firstCycle()) + ".." + std::to_string(log_.lastCycle())) +
                ")");
  // The records of `cycle` come from stepping it, so start after a snapshot before it.
  std::uint64_t snap = 0;
  std::string how = "from the first cycle";
  if (state() && cycle > log_.firstCycle() && log_.nearestSnapshot(cycle - 1, snap)) {
    rebuild(snap + 1);
    log_.loadSnapshot(snap, *built_.snapshotable);
    how = "from the snapshot after cycle " + std::to_string(snap);
  } else {
    rebuild(log_.firstCycle());
  }
  while (nextCycle() <= cycle)
    if (!step()) break;
  return how;
}

std::vector<FlatField> ReplaySession::flatten() const {
  std::vector<FlatField> v = flattenInput(input());
  std::vector<FlatField> o = flattenOutput(output());
  v.insert(v.end(), o.begin(), o.end());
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
    do {
      if (log.fullOutput(s.cycle(), logged)) {
        r.fields = differences(flattenOutput(logged), flattenOutput(s.output()));
        r.fields_cycle = s.cycle();
        break;
      }
    } while (s.step());
    r.cycles = r.divergent_cycle - log.firstCycle() + 1;
    return r;
  }
  return r;
}

// --- diff

namespace {

void headerDifferences(const LogHeader& a, const LogHeader& b, std::vector<std::string>& out) {
  if (a.controller != b.controller) out.push_back("controller: " + a.controller + " vs " + b.controller);
  for (const auto& f : a.files) {
    if (!b.hasFile(f.role)) out.push_back("config '" + f.role + "' only in A");
    else if (b.file(f.role).text != f.text)
      out.push_back("config '" + f.role + "' differs (" + f.path + " vs " + b.file(f.role).path + ")");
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
    if (fa && fb) {
      d.fields = differences(flattenOutput(oa), flattenOutput(ob));
      return d;
    }
    if (!registry) {
      d.note = "only the outputs' hashes are logged at this cycle";
      return d;
    }
    ReplaySession sa(a, *registry), sb(b, *registry);
    sa.gotoCycle(c);
    sb.gotoCycle(c);
    d.fields = differences(flattenOutput(fa ? oa : sa.output()), flattenOutput(fb ? ob : sb.output()));
    d.note = "outputs rebuilt by replaying both logs";
    if (!sa.outputMatches() || !sb.outputMatches())
      d.note += " (warning: a replay does not reproduce its own log here; run replay --verify)";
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
