#pragma once
/// @file
/// The deterministic core's interface: a controller is a step function from
/// one CycleInput to one CycleOutput. Implementations read no clock, random
/// source, environment or file, start no thread, and allocate nothing in step().

#include "locoman/runtime/cycle_records.hpp"

namespace locoman {

class Controller {
 public:
  virtual ~Controller() = default;
  /// One 1 kHz cycle. `out` is fully overwritten.
  virtual void step(const CycleInput& in, CycleOutput& out) = 0;
};

/// A controller whose whole mutable state can be saved and restored (the run
/// log's snapshots, the replay debugger's `goto`). visitState() visits every
/// mutable field once (core/field_visitor.hpp); the same function saves
/// (an encoder reads the fields), loads (a decoder writes them) and prints.
/// Contract: for two controllers built from the same configuration, loading
/// into one the state saved from the other after tick t makes both produce
/// identical outputs from tick t + 1 on. Configuration and values derived
/// from it at construction are not state. Not called inside step().
///
/// snapshotReady() false: at this tick the state is not whole (e.g. a solve
/// in progress on a coroutine); the run log takes its periodic snapshot at
/// the next tick where it is.
class SnapshotableController : public Controller {
 public:
  virtual void visitState(FieldVisitor& v) = 0;
  virtual bool snapshotReady() const { return true; }
};

/// The world side of the boundary: simulator, hardware or a replayed log.
class IoBackend {
 public:
  virtual ~IoBackend() = default;
  /// Fills the input record of `tick`; returns false when the source has ended.
  virtual bool read(std::uint64_t tick, CycleInput& in) = 0;
  /// Applies the controller's output (torques, CAN frames) and advances the world one tick.
  virtual void write(const CycleOutput& out) = 0;
};

/// Replaces the object and door observations of a CycleInput: an estimator
/// (camera, motion capture, ...) in place of the simulator's ground truth.
/// The IO backend calls it after filling the rest of the record, so it sees
/// the whole input (in simulation including the ground truth it replaces).
/// It must set `source = ObservationSource::kEstimate` on what it writes and
/// may clear `valid`. Runs inside the cycle: same determinism rules as a
/// controller (no clock, random source, file, thread or allocation).
class ObservationEstimator {
 public:
  virtual ~ObservationEstimator() = default;
  virtual void estimate(CycleInput& in) = 0;
};

/// Sees every record pair (run log, metrics). Called outside the controller.
class CycleObserver {
 public:
  virtual ~CycleObserver() = default;
  virtual void onCycle(const CycleInput& in, const CycleOutput& out) = 0;
};

}  // namespace locoman
