#include "locoman/locomotion/gait_scheduler.hpp"

#include <string>

#include "locoman/core/error.hpp"
#include "locoman/core/hash.hpp"

namespace locoman {
namespace {

std::int64_t cyclePosition(const GaitPattern& g, std::uint64_t start_tick, std::uint64_t tick, int leg) {
  const std::int64_t elapsed = tick > start_tick ? static_cast<std::int64_t>(tick - start_tick) : 0;
  return (elapsed + g.offset_ticks[leg]) % g.period_ticks;
}

// True if no leg is mid-swing: every leg in stance or exactly at lift-off.
bool noLegMidSwing(const GaitPattern& g, std::uint64_t start_tick, std::uint64_t tick) {
  for (int leg = 0; leg < kNumLegs; ++leg)
    if (cyclePosition(g, start_tick, tick, leg) > g.stance_ticks) return false;
  return true;
}

}  // namespace

GaitScheduler::GaitScheduler(const std::array<GaitPattern, kNumGaitTypes>& gaits) : gaits_(gaits) {
  for (int i = 0; i < kNumGaitTypes; ++i) {
    const GaitPattern& g = gaits_[i];
    const std::string name = gaitName(static_cast<GaitType>(i));
    if (g.period_ticks <= 0 || g.stance_ticks <= 0 || g.stance_ticks > g.period_ticks)
      throw Error("gait '" + name + "': period and stance ticks must satisfy 0 < stance <= period");
    bool safe = false;
    for (std::int64_t t = 0; t < g.period_ticks && !safe; ++t) safe = noLegMidSwing(g, 0, static_cast<std::uint64_t>(t));
    if (!safe)
      throw Error("gait '" + name + "': some leg is always mid-swing, so the gait could never be left safely");
  }
  reset(GaitType::kStand, 0);
}

void GaitScheduler::reset(GaitType type, std::uint64_t tick) {
  gait_ = pending_ = type;
  start_tick_ = tick;
  tick_ = tick;
  updated_ = false;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    legs_[leg] = legPhase(gaits_[static_cast<int>(gait_)], start_tick_, tick, leg);
    lifted_[leg] = touched_[leg] = false;
  }
}

void GaitScheduler::requestGait(GaitType type) { pending_ = type; }

LegPhase GaitScheduler::legPhase(const GaitPattern& g, std::uint64_t start_tick, std::uint64_t tick, int leg) {
  const std::int64_t p = cyclePosition(g, start_tick, tick, leg);
  LegPhase s;
  if (p < g.stance_ticks) {
    s.stance = true;
    s.phase = static_cast<double>(p) / static_cast<double>(g.stance_ticks);
    s.ticks_left = g.stance_ticks - p;
  } else {
    s.stance = false;
    s.phase = static_cast<double>(p - g.stance_ticks) / static_cast<double>(g.period_ticks - g.stance_ticks);
    s.ticks_left = g.period_ticks - p;
  }
  return s;
}

bool GaitScheduler::safeToSwitch(std::uint64_t tick) const {
  return noLegMidSwing(gaits_[static_cast<int>(gait_)], start_tick_, tick);
}

std::uint64_t GaitScheduler::nextSafeTick(std::uint64_t from) const {
  const std::int64_t period = gaits_[static_cast<int>(gait_)].period_ticks;
  for (std::int64_t k = 0; k < period; ++k)
    if (safeToSwitch(from + static_cast<std::uint64_t>(k))) return from + static_cast<std::uint64_t>(k);
  return from;  // unreachable: the constructor proved every gait has a safe tick per period
}

void GaitScheduler::update(std::uint64_t tick) {
  if (updated_ && tick < tick_) tick = tick_;  // time never runs backwards
  if (pending_ != gait_ && safeToSwitch(tick)) {
    gait_ = pending_;
    start_tick_ = tick;
  }
  const GaitPattern& g = gaits_[static_cast<int>(gait_)];
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const LegPhase next = legPhase(g, start_tick_, tick, leg);
    lifted_[leg] = legs_[leg].stance && !next.stance;
    touched_[leg] = !legs_[leg].stance && next.stance;
    // The first update after reset() reports a leg that starts in swing as lifting off.
    if (!updated_) {
      lifted_[leg] = !next.stance;
      touched_[leg] = false;
    }
    legs_[leg] = next;
  }
  tick_ = tick;
  updated_ = true;
}

std::int64_t GaitScheduler::stanceTicks() const { return gaits_[static_cast<int>(gait_)].stance_ticks; }

std::int64_t GaitScheduler::swingTicks() const {
  const GaitPattern& g = gaits_[static_cast<int>(gait_)];
  return g.period_ticks - g.stance_ticks;
}

std::array<bool, kNumLegs> GaitScheduler::contactAt(std::uint64_t tick) const {
  std::array<bool, kNumLegs> c{};
  if (tick < tick_) tick = tick_;
  const GaitPattern* g = &gaits_[static_cast<int>(gait_)];
  std::uint64_t start = start_tick_;
  if (pending_ != gait_) {
    const std::uint64_t switch_tick = nextSafeTick(tick_);
    if (tick >= switch_tick) {
      g = &gaits_[static_cast<int>(pending_)];
      start = switch_tick;
    }
  }
  for (int leg = 0; leg < kNumLegs; ++leg) c[leg] = cyclePosition(*g, start, tick, leg) < g->stance_ticks;
  return c;
}

void GaitScheduler::contactSchedule(std::uint64_t tick, int steps, std::int64_t dt_ticks,
                                    std::array<bool, kNumLegs>* out) const {
  for (int k = 0; k < steps; ++k) out[k] = contactAt(tick + static_cast<std::uint64_t>(k * dt_ticks));
}

void GaitScheduler::hashInto(std::uint64_t& h) const {
  FieldHasher x{h};
  x.i64(static_cast<std::int64_t>(gait_));
  x.i64(static_cast<std::int64_t>(pending_));
  x.u64(start_tick_);
  x.u64(tick_);
  x.flag(updated_);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    x.flag(legs_[leg].stance);
    x.f64(legs_[leg].phase);
    x.i64(legs_[leg].ticks_left);
    x.flag(lifted_[leg]);
    x.flag(touched_[leg]);
  }
  h = x.h;
}

void GaitScheduler::visitState(FieldVisitor& v) {
  std::int32_t gait = static_cast<std::int32_t>(gait_), pending = static_cast<std::int32_t>(pending_);
  visitEnumAs<GaitType>(v, {"gait"}, gait);
  visitEnumAs<GaitType>(v, {"pending"}, pending);
  // A decoded gait outside the known ones keeps the current one (a damaged snapshot fails elsewhere).
  if (gait >= 0 && gait < kNumGaitTypes) gait_ = static_cast<GaitType>(gait);
  if (pending >= 0 && pending < kNumGaitTypes) pending_ = static_cast<GaitType>(pending);
  v.field({"start_tick"}, start_tick_);
  v.field({"tick"}, tick_);
  v.field({"updated"}, updated_);
  for (int i = 0; i < kNumLegs; ++i) {
    LegPhase& l = legs_[static_cast<std::size_t>(i)];
    v.beginGroup({"leg", i});
    v.field({"stance"}, l.stance);
    v.field({"phase"}, l.phase);
    auto left = static_cast<std::uint64_t>(l.ticks_left);
    v.field({"ticks_left"}, left);
    l.ticks_left = static_cast<std::int64_t>(left);
    v.field({"lifted"}, lifted_[static_cast<std::size_t>(i)]);
    v.field({"touched"}, touched_[static_cast<std::size_t>(i)]);
    v.endGroup();
  }
}

}  // namespace locoman
