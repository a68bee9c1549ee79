#pragma once
/// @file
/// The replay debugger's command interpreter (`locoman replay LOG`). One
/// command a line; output goes to the given stream, so a session can be
/// scripted (stdin that is not a terminal, --exec) and tested.
///
///   step [N]            run N cycles (default 1)
///   continue            run until a breakpoint, a watched value changes, or the end
///   reverse-step [N]    go back N cycles (default 1)
///   reverse-continue    go back to the latest earlier cycle where a breakpoint fires or a
///                       watched value changes (ignore counts apply forward only)
///   reverse-finish      go back to the first cycle of the current phase
///   break cycle N       stop when cycle N has run
///   break phase NAME    stop when the output's phase becomes NAME: every phase of that
///                       name (a mission may have several), or one phase index
///   break when EXPR     stop on the cycle EXPR becomes true (edge: false, or unknown, at
///                       the cycle before); EXPR in the language of replay/expression.hpp
///   break while EXPR    stop on every cycle EXPR holds (level)
///   ignore N COUNT      let breakpoint N pass its next COUNT hits
///   delete N            remove breakpoint N
///   goto N | Ts | phase NAME   cycle N, the cycle at T seconds (6.359s), the first cycle of
///                       the first phase NAME; through the nearest snapshot
///   print [-full] PATH  a field (an enum or phase with its name), or every field under a
///                       prefix (scalar arrays on one line; long ones and arrays of records
///                       summarised unless -full)
///   fields [PREFIX]     every path of the records' schema with its type, unit and names
///   watch PATH          print PATH whenever it changes; continue and reverse-continue stop there
///   trace PATH... [--from C|Ts] [--to C|Ts] --csv FILE   the paths at every cycle, to CSV
///   where               cycle, time, phase, sub-phase, why the last stop
///   info [breakpoints]  the log, the current cycle, breakpoints and watches
///   help, quit
///
/// Reverse execution re-executes forward from snapshots (the log's, every
/// snapshot_every cycles): reverse-step re-runs at most one snapshot interval;
/// reverse-continue and reverse-finish scan back one interval at a time, then
/// re-run at most one interval to the cycle found (docs/replay.md).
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
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "locoman/replay/expression.hpp"
#include "locoman/replay/replay_session.hpp"

namespace locoman::replay {

/// User text echoed in a message: at most 80 characters, then "..." (a
/// command line may be megabytes long).
std::string clipEcho(const std::string& text);
/// A cycle's time in seconds, to the tick ("6.359").
std::string secondsText(std::uint64_t cycle);

class Debugger {
 public:
  Debugger(ReplaySession& session, std::ostream& out);
  /// Executes one command line; returns false after `quit`. Errors are printed, never thrown.
  bool execute(const std::string& line);
  /// Adds a breakpoint from "cycle N", "phase NAME", "when EXPR" or "while EXPR"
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
  /// Completions of the word `text` (commands when `first_word`, else paths and names).
  std::vector<std::string> complete(const std::string& text, bool first_word) const;
  /// Writes CSV (cycle, time_s, a column per path; empty where a path has no value) of cycles
  /// from..to (both in the log), replaying them; ends there. Returns the rows written.
  std::uint64_t traceTo(const std::vector<std::string>& paths, std::uint64_t from, std::uint64_t to, std::ostream& csv);
  /// A cycle given as N or as seconds (6.359s), checked against the log; throws Error "USAGE: ...".
  std::uint64_t parseCycle(const std::string& text, const std::string& usage) const;
  /// Parses an expression against this log's fields (break when / while).
  Expression parseExpression(const std::string& text) const;

 private:
  struct Breakpoint {
    enum class Kind { kCycle, kPhase, kWhen, kWhile } kind;
    std::uint64_t cycle = 0;
    std::vector<int> phases;  ///< kPhase: every phase index with the name
    Expression expr;          ///< kWhen, kWhile
    std::string text;
    int id = 0;
    std::uint64_t ignore = 0;  ///< hits still to let pass (forward)
    std::uint64_t hits = 0;
    bool was_true = false;  ///< kWhen: the expression held at the cycle before
  };
  struct Watch {
    std::string path;
    bool have = false;
    FieldValue last;
  };
  /// What the cycle that just ran triggers.
  struct Stop {
    const Breakpoint* breakpoint = nullptr;
    std::string watch;  ///< a watch's change, "watch PATH: A -> B at cycle N"
    bool any() const { return breakpoint || !watch.empty(); }
  };
  /// After a cycle ran: the breakpoints' and watches' values compared with the cycle before
  /// (then remembered). `breaks`: report breakpoints (`forward`: count hits, honour ignore counts);
  /// `watches`: report watch changes (`print`: print them).
  Stop observe(bool breaks, bool forward, bool watches, bool print);
  /// Forgets the values of the cycle before (a jump): the next observe() compares with nothing.
  void forget();
  /// At a new position after a jump: the current cycle's values remembered, nothing reported.
  void settle();
  /// The latest cycle c <= `hi` for which `fires` (called after each re-executed cycle, with
  /// whether the cycle before it ran in this scan too) holds; false if none from the first cycle.
  /// Re-executes back from snapshots, one interval at a time.
  bool scanBack(std::uint64_t hi, const std::function<bool(bool)>& fires, std::uint64_t& found);
  bool holds(const Expression& e) const;
  void run(std::uint64_t max_steps, bool stop_at_breaks);
  void reverseStep(std::uint64_t n);
  void reverseContinue();
  void reverseFinish();
  void gotoCommand(const std::vector<std::string>& w);
  void trace(const std::vector<std::string>& w);
  void location() const;
  void whereCommand() const;
  void print(const std::string& path, bool full) const;
  void fields(const std::string& prefix) const;
  void info() const;
  void infoBreakpoints() const;
  void help() const;
  void dispatch(const std::vector<std::string>& w);
  bool parseValue(const std::string& path, const std::string& text, double& value) const;
  std::string symbol(const std::string& path, const FieldValue& value) const;
  /// The schema entry of a full path (null: none); the schema is built on first use.
  const SchemaField* schemaField(const std::string& full) const;
  const std::vector<SchemaField>& schema() const;
  /// "cycles F..L" or "no readable cycle".
  std::string cycleRange() const;
  void noteDivergence();

  ReplaySession& s_;
  std::ostream& out_;
  std::vector<Breakpoint> breaks_;
  std::vector<Watch> watches_;
  int next_id_ = 1;
  int previous_phase_ = -1;  ///< the phase at the cycle before (-1: none)
  std::string last_stop_ = "no command has run";
  int errors_ = 0;
  bool last_failed_ = false;
  std::string last_error_;
  bool diverged_ = false;
  std::uint64_t divergent_cycle_ = 0;
  mutable std::vector<SchemaField> schema_;
};

}  // namespace locoman::replay
