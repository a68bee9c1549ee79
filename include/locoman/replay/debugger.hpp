#pragma once
/// @file
/// The replay debugger's command interpreter (`locoman replay LOG`). One
/// command a line; output goes to the given stream, so a session can be
/// scripted (stdin that is not a terminal, --exec) and tested.
///
///   step [N]            run N cycles (default 1)
///   continue            run until a breakpoint, a watched value changes, or the end
///   break cycle N       stop when cycle N has run
///   break phase NAME    stop when the output's phase becomes NAME (a name or number)
///   break when EXPR     stop when EXPR holds: PATH OP VALUE, OP one of < <= > >= == !=,
///                       VALUE a number, true/false, ok (status 0), a phase or arm state name
///   delete N            remove breakpoint N
///   goto N              reach cycle N through the nearest snapshot
///   print PATH          a field (with its name for phases, arm states, solver statuses), or every field under a prefix
///   watch PATH          print PATH whenever it changes; continue stops there
///   info                the log, the current cycle, breakpoints and watches
///   help, quit
///
/// Paths: in.*, out.*, state.* as FieldFlattener names them (in.base.rpy_rad[1]),
/// aliases (base.roll / pitch / yaw, base.x / y / z, mpc.status, phase, tick), and
/// short forms found by trying the prefixes in., out., out.diag., state.
/// (arm.replies_missed is out.diag.arm.replies_missed).

#include <iosfwd>
#include <string>
#include <vector>

#include "locoman/replay/replay_session.hpp"

namespace locoman::replay {

class Debugger {
 public:
  Debugger(ReplaySession& session, std::ostream& out);
  /// Executes one command line; returns false after `quit`. Errors are printed, never thrown.
  bool execute(const std::string& line);
  /// The full path a user's path stands for; empty if no field matches.
  std::string resolve(const std::string& path) const;

 private:
  struct Breakpoint {
    enum class Kind { kCycle, kPhase, kWhen } kind;
    std::uint64_t cycle = 0;
    int phase = 0;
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
  bool parseValue(const std::string& path, const std::string& text, double& value) const;
  std::string symbol(const std::string& path, const FieldValue& value) const;

  ReplaySession& s_;
  std::ostream& out_;
  std::vector<Breakpoint> breaks_;
  std::vector<Watch> watches_;
  int next_id_ = 1;
};

}  // namespace locoman::replay
