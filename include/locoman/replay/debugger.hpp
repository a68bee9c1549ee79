#pragma once
/// @file
/// The replay debugger's command interpreter (`locoman replay LOG`). One
/// command a line; output goes to the given stream, so a session can be
/// scripted (stdin that is not a terminal, --exec) and tested.
///
///   step [N]            run N cycles (default 1)
///   continue            run until a breakpoint, a watched value changes, or the end
///   break cycle N       stop when cycle N has run
///   break phase NAME    stop when the output's phase becomes NAME: every phase of that
///                       name (a mission may have several), or one phase index
///   break when EXPR     stop when EXPR holds: PATH OP VALUE, OP one of < <= > >= == !=,
///                       VALUE a number, true/false, ok (status 0), a phase name or the
///                       name of a value of the field's enum (core/enum_names.hpp)
///   delete N            remove breakpoint N
///   goto N              reach cycle N through the nearest snapshot
///   print PATH          a field (an enum or phase with its name), or every field under a prefix
///   watch PATH          print PATH whenever it changes; continue stops there
///   info                the log, the current cycle, breakpoints and watches
///   help, quit
///
/// Paths: in.*, out.*, state.* as FieldFlattener names them (in.base.rpy_rad[1]),
/// aliases (base.roll / pitch / yaw, base.x / y / z, mpc.status, phase, tick), and
/// short forms found by trying the prefixes in., out., out.diag., state.
/// (arm.replies_missed is out.diag.arm.replies_missed). A path the records'
/// schema has but this cycle does not (an element of a list that is empty
/// now: state.mission.outcomes[0].outcome) is accepted by break when and watch.
///
/// A command that fails prints "error: ..." and counts in errors(); a
/// replayed output that differs from the log sets diverged(). Scripts
/// (--exec, stdin that is not a terminal) use them for their exit status.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "locoman/replay/replay_session.hpp"

namespace locoman::replay {

/// User text echoed in a message: at most 80 characters, then "..." (a
/// command line may be megabytes long).
std::string clipEcho(const std::string& text);

class Debugger {
 public:
  Debugger(ReplaySession& session, std::ostream& out);
  /// Executes one command line; returns false after `quit`. Errors are printed, never thrown.
  bool execute(const std::string& line);
  /// Adds a breakpoint from "cycle N", "phase NAME" or "when PATH OP VALUE"
  /// and prints it; throws Error (naming what is wrong) if it can never hold.
  void addBreakpoint(const std::string& spec);
  /// The full path a user's path stands for: a field of this cycle, else a
  /// path of the records' schema; empty if neither has it.
  std::string resolve(const std::string& path) const;
  /// Commands that failed so far, and the last one's message.
  int errors() const { return errors_; }
  bool lastFailed() const { return last_failed_; }
  const std::string& lastError() const { return last_error_; }
  /// True once a replayed output differed from the log; the first such cycle.
  bool diverged() const { return diverged_; }
  std::uint64_t divergentCycle() const { return divergent_cycle_; }

 private:
  struct Breakpoint {
    enum class Kind { kCycle, kPhase, kWhen } kind;
    std::uint64_t cycle = 0;
    std::vector<int> phases;  ///< kPhase: every phase index with the name
    std::string path, op, text;
    double value = 0.0;
    int id = 0;
  };
  struct Watch {
    std::string path;
    bool have = false;
    FieldValue last;
  };
  void run(std::uint64_t max_steps, bool stop_at_breaks);
  /// The breakpoint that holds after the current cycle (null: none).
  const Breakpoint* hit(int previous_phase) const;
  bool updateWatches(bool print);
  void where() const;
  void print(const std::string& path) const;
  void info() const;
  void help() const;
  void dispatch(const std::vector<std::string>& w);
  bool parseValue(const std::string& path, const std::string& text, double& value) const;
  std::string symbol(const std::string& path, const FieldValue& value) const;
  /// The schema entry of a full path (null: none); the schema is built on first use.
  const SchemaField* schemaField(const std::string& full) const;
  /// "cycles F..L" or "no readable cycle".
  std::string cycleRange() const;

  ReplaySession& s_;
  std::ostream& out_;
  std::vector<Breakpoint> breaks_;
  std::vector<Watch> watches_;
  int next_id_ = 1;
  int errors_ = 0;
  bool last_failed_ = false;
  std::string last_error_;
  bool diverged_ = false;
  std::uint64_t divergent_cycle_ = 0;
  mutable std::vector<SchemaField> schema_;
};

}  // namespace locoman::replay
