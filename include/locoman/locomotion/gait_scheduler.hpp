#pragma once
/// @file
/// Gait scheduler: which legs are in stance, each leg's swing / stance phase
/// at 1 kHz, and the contact schedule over the MPC horizon. Everything is
/// computed from the tick counter in whole ticks (no clock), so the same ticks
/// give the same schedule bit for bit.
///
/// A gait switch requested with requestGait() takes effect at the first tick
/// at which no leg of the current gait is mid-swing (every leg in stance or
/// exactly at lift-off), so no foot is declared in contact in the air. The new
/// gait starts at phase 0 at that tick; horizon predictions include the switch.

#include <array>
#include <cstdint>

#include "locoman/core/field_visitor.hpp"
#include "locoman/core/types.hpp"
#include "locoman/locomotion/locomotion_config.hpp"

namespace locoman {

/// State of one leg at one tick.
struct LegPhase {
  bool stance = true;
  double phase = 0.0;         ///< phase within the current stance or swing, in [0, 1)
  std::int64_t ticks_left = 0;  ///< ticks until the current stance or swing ends
};

class GaitScheduler {
 public:
  /// `gaits` indexed by GaitType; the scheduler starts in kStand at tick 0.
  explicit GaitScheduler(const std::array<GaitPattern, kNumGaitTypes>& gaits);

  /// Restarts in `type` at phase 0 at `tick` immediately (use at start-up).
  void reset(GaitType type, std::uint64_t tick);
  /// Asks for a gait switch at the next safe tick at or after the current one.
  void requestGait(GaitType type);
  /// Advances to `tick` (monotonic, not before the last update); applies a
  /// pending switch when it becomes safe. Call once per cycle before queries.
  void update(std::uint64_t tick);

  GaitType gait() const { return gait_; }
  bool switchPending() const { return pending_ != gait_; }
  const LegPhase& leg(int leg) const { return legs_[leg]; }
  bool inStance(int leg) const { return legs_[leg].stance; }
  /// Swing phase in [0, 1) of a swinging leg (0 for a stance leg).
  double swingPhase(int leg) const { return legs_[leg].stance ? 0.0 : legs_[leg].phase; }
  /// Stance / swing durations of the current gait, in ticks.
  std::int64_t stanceTicks() const;
  std::int64_t swingTicks() const;
  /// True on the first tick of a leg's swing (lift-off) / stance (touch-down) since the last update.
  bool liftedOff(int leg) const { return lifted_[leg]; }
  bool touchedDown(int leg) const { return touched_[leg]; }

  /// Contact of every leg at a future tick (>= the last update), accounting
  /// for a pending switch.
  std::array<bool, kNumLegs> contactAt(std::uint64_t tick) const;
  /// Contact schedule over a horizon: row k is the contact at tick + k * dt_ticks
  /// (the start of MPC interval k). `out` must have room for `steps` rows.
  void contactSchedule(std::uint64_t tick, int steps, std::int64_t dt_ticks,
                       std::array<bool, kNumLegs>* out) const;

  /// Folds the scheduler's mutable state (gait, pending gait, start and last
  /// tick, per-leg phases and edges) into an FNV-1a 64 hash (core/hash.hpp).
  void hashInto(std::uint64_t& h) const;
  /// Visits the same mutable state field by field (core/field_visitor.hpp:
  /// saves, loads or prints it; the run log's snapshots).
  void visitState(FieldVisitor& v);

  /// Phase state of `leg` for a given pattern and start tick (pure function).
  static LegPhase legPhase(const GaitPattern& g, std::uint64_t start_tick, std::uint64_t tick, int leg);

 private:
  bool safeToSwitch(std::uint64_t tick) const;
  std::uint64_t nextSafeTick(std::uint64_t from) const;

  std::array<GaitPattern, kNumGaitTypes> gaits_;
  GaitType gait_ = GaitType::kStand;
  GaitType pending_ = GaitType::kStand;
  std::uint64_t start_tick_ = 0;
  std::uint64_t tick_ = 0;
  bool updated_ = false;
  std::array<LegPhase, kNumLegs> legs_{};
  std::array<bool, kNumLegs> lifted_{};
  std::array<bool, kNumLegs> touched_{};
};

}  // namespace locoman
