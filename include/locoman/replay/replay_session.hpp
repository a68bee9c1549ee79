#pragma once
/// @file
/// Replaying a run log: the controller rebuilt from the log's header is fed
/// the logged inputs through the same CycleLoop as the run (a LogBackend is
/// its IoBackend), and each output is compared with the logged hash.
///
///  - ReplaySession: step by step, goto any cycle (through the nearest
///    snapshot when the controller is a SnapshotableController, else from the
///    first cycle), the current records and state; the debugger's engine.
///  - verifyLog: every cycle; the first divergent cycle with its fields.
///  - diffLogs: the first cycle where two logs differ, in inputs or outputs.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"
#include "locoman/replay/codec.hpp"
#include "locoman/replay/controller_registry.hpp"
#include "locoman/replay/run_log_reader.hpp"
#include "locoman/runtime/cycle_loop.hpp"

namespace locoman::replay {

/// The IoBackend of a replay: read(tick) is the logged input; write() does nothing.
class LogBackend final : public IoBackend {
 public:
  explicit LogBackend(const RunLogReader& log) : log_(log) {}
  bool read(std::uint64_t tick, CycleInput& in) override;
  /// The logged truth of the tick read last (for observers; the controller gets only the input).
  void readTruth(SimTruth& truth) override;
  void write(const CycleOutput&) override {}

 private:
  const RunLogReader& log_;
  std::uint64_t tick_ = 0;
};

class ReplaySession {
 public:
  /// Throws Error if the log's controller kind is unknown or its configs do not load.
  ReplaySession(const RunLogReader& log, const ControllerRegistry& registry);
  /// A what-if replay: the controller built from `header` (the log's with changed configs,
  /// headerWithOverrides) and fed the log's inputs; outputs compared with the log's.
  ReplaySession(const RunLogReader& log, const ControllerRegistry& registry, const LogHeader& header);
  /// The header the controller is built from (the log's, or a what-if's).
  const LogHeader& header() const { return header_; }

  const RunLogReader& log() const { return log_; }
  const ControllerKind& kind() const { return kind_; }
  /// True once a cycle has run (input(), output() are then that cycle's).
  bool started() const { return started_; }
  /// The cycle that ran last (valid when started()).
  std::uint64_t cycle() const { return cycle_; }
  /// The cycle step() runs next.
  std::uint64_t nextCycle() const { return loop_->nextTick(); }
  bool atEnd() const { return !log_.hasCycle(nextCycle()); }

  /// Runs the next cycle; false at the end of the log.
  bool step();
  /// Rebuilds the controller and runs up to and including `cycle`, starting
  /// after the nearest snapshot at or before it (or from the first cycle).
  /// A snapshot that does not load (a damaged block) is passed over for the
  /// one before it. Returns how ("from the snapshot after cycle 3000" / "from
  /// the first cycle", with the snapshots passed over and why).
  std::string gotoCycle(std::uint64_t cycle);
  /// gotoCycle's first half: the controller rebuilt after the nearest loadable snapshot before
  /// `cycle` (or at the first cycle), nothing run yet: nextCycle() <= cycle. Returns how.
  std::string rewindTo(std::uint64_t cycle);
  /// Cycles run by step() since the session began (what going back cost: reverse execution).
  std::uint64_t cyclesExecuted() const { return cycles_executed_; }

  const CycleInput& input() const { return loop_->lastInput(); }
  const CycleOutput& output() const { return loop_->lastOutput(); }
  const SimTruth& truth() const { return loop_->lastTruth(); }
  /// The last step's output hash equals the logged one.
  bool outputMatches() const { return matches_; }
  /// The controller's state, or null if it does not expose one.
  SnapshotableController* state() const { return built_.snapshotable; }
  /// Every field of input, output and state ("in.*", "out.*", "state.*").
  std::vector<FlatField> flatten() const;
  /// The value at a full path; false if no such field.
  bool lookup(const std::string& path, FieldValue& value) const;
  /// The state's schema as the log's snapshots and the live state have it: an array visited
  /// up to its count (a plan's knots) has the elements it had at its longest. Empty when the
  /// controller exposes no state. Builds a second controller (the live one is not touched).
  std::vector<SchemaField> stateSchemaOverSnapshots() const;
  /// Every path the session's records can have: the input's, the output's, the state's over the
  /// snapshots (what flatten() and lookup() can return, lists' elements as "[*]"). A record added
  /// to the session (flatten, lookup) belongs here too; the debugger's `fields`, completion and
  /// its check of paths read only this.
  std::vector<SchemaField> schema() const;

 private:
  void rebuild(std::uint64_t first_cycle);

  const RunLogReader& log_;
  LogHeader header_;
  ControllerKind kind_;  // a copy (the registry may be a temporary), with the built controller's phase names
  LogBackend backend_;
  BuiltController built_;
  std::unique_ptr<CycleLoop> loop_;
  std::vector<std::uint8_t> scratch_;
  bool started_ = false;
  std::uint64_t cycle_ = 0;
  bool matches_ = true;
  std::uint64_t cycles_executed_ = 0;
};

/// The log's header with `--set` overrides applied to its texts, as `run` applies them: a path
/// whose first component is a config role of the header (mpc.*, pose.*, planner.*, robot.*,
/// locomotion.*, mission_controller.*, ...) changes that text, a header parameter's name
/// (controller) the parameter, any other path the mission's text (phases.2.lift_time_s).
/// Throws Error naming the override when its file has no such key or no file takes it.
LogHeader headerWithOverrides(const LogHeader& header, const std::vector<ConfigOverride>& overrides);

/// A what-if replay's finding: where the outputs first differ from the recording.
struct WhatIfReport {
  std::uint64_t cycles = 0;  ///< cycles replayed (up to and including the first difference)
  bool identical = true;
  std::uint64_t divergent_cycle = 0;
  int phase = 0;  ///< the recorded run's phase there
  /// Fields that differ there (a = recorded, b = what-if), from a replay of the unchanged
  /// controller beside the changed one.
  std::vector<FieldDifference> fields;
};
/// Replays the log's inputs (open loop: the recorded world) through the controller of
/// `changed`, from the snapshot before `from` (or the first cycle).
WhatIfReport whatIf(const RunLogReader& log, const ControllerRegistry& registry, const LogHeader& changed,
                    std::uint64_t from);

/// What verifyLog compared. Whether the log itself is whole is the reader's
/// (RunLogReader::completeness()); a command needs both to say "verified".
struct VerifyReport {
  std::uint64_t cycles = 0;      ///< cycles replayed (up to and including a divergence)
  bool identical = true;
  std::uint64_t divergent_cycle = 0;
  /// The log holds the full output record at the divergent cycle (false: only the output's hash).
  bool divergent_full = false;
  /// Fields that differ (logged = a, replayed = b) at the divergent cycle, or
  /// at `fields_cycle` (the next cycle whose full output is logged) when only
  /// the hash was logged there. May be empty even so: the fields at
  /// `fields_cycle` agree again, or the hashes differ in no printed field.
  std::vector<FieldDifference> fields;
  bool has_fields_cycle = false;  ///< a cycle with a full output record was found at or after the divergence
  std::uint64_t fields_cycle = 0;
};
VerifyReport verifyLog(const RunLogReader& log, const ControllerRegistry& registry);

struct LogDiff {
  bool identical = true;
  std::uint64_t cycle = 0;
  std::string what;  ///< "input", "output", "length"
  std::vector<FieldDifference> fields;
  /// What else is known; for an output difference with no differing field
  /// it says what is (which records each log holds at `cycle`), never empty then.
  std::string note;
  /// Header differences: the controller, each config whose text differs with
  /// every key whose value differs and both values, parameters.
  std::vector<std::string> config_differences;
};
/// Outputs that differ where only hashes are logged are rebuilt by replaying
/// both logs (`registry` may be null: then only the hash difference is reported).
LogDiff diffLogs(const RunLogReader& a, const RunLogReader& b, const ControllerRegistry* registry);

}  // namespace locoman::replay
