#pragma once
/// @file
/// The deterministic core's interface: a controller is a step function from
/// one CycleInput (sensors) to one CycleOutput. The simulator's truth
/// (SimTruth) goes to observers only; Controller::step never receives it. Implementations read no clock, random
/// source, environment or file, start no thread, and allocate nothing in step().

#include "locoman/runtime/cycle_records.hpp"
#include "locoman/runtime/sim_truth.hpp"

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
  /// The truth of the tick of the last read(), for observers (CycleLoop hands
  /// it to CycleObserver::onCycle). Default: none (valid = false), as on hardware.
  virtual void readTruth(SimTruth& truth) { truth = SimTruth{}; }
  /// Applies the controller's output (torques, CAN frames) and advances the world one tick.
  virtual void write(const CycleOutput& out) = 0;
};

/// Replaces the object and door measurements of a CycleInput (e.g. a test's
/// biased perception). The IO backend calls it after filling the rest of the
/// record. It must set `source = ObservationSource::kEstimate` on what it
/// writes and may clear `valid`. Runs inside the cycle: same determinism rules as a
/// controller (no clock, random source, file, thread or allocation).
class ObservationEstimator {
 public:
  virtual ~ObservationEstimator() = default;
  virtual void estimate(CycleInput& in) = 0;
};

/// Sees every cycle's records and the simulator's truth of that tick (run
/// log, metrics, report, viewer). Called outside the controller.
class CycleObserver {
 public:
  virtual ~CycleObserver() = default;
  virtual void onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) = 0;
};

}  // namespace locoman
