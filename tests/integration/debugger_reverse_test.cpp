// The replay debugger going backwards and stopping where something begins
// (issue 22, items 1 and 2): reverse-step / reverse-continue / reverse-finish
// on snapshots and re-execution, their cost bounded by the snapshot interval;
// break when (edge) and break while (level), ignore counts, watches in both
// directions; and the case, the baseline's 8 kg fall, found in a
// handful of commands.

#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "support/debugger_logs.hpp"
#include "support/program_runner.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::runLocoman;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

const fs::path& standLog() { return test::standLog3s(); }
const fs::path& baselineFallLog() { return test::baseline8kgFallLog(); }
using test::replayExec;

/// The number in "(N cycles re-executed)" after `after`; -1 if absent.
long reexecuted(const std::string& text, const std::string& after) {
  const std::size_t at = text.find(after);
  if (at == std::string::npos) return -1;
  std::smatch m;
  const std::string rest = text.substr(at);
  if (!std::regex_search(rest, m, std::regex("\\((?:[^()]*; )?([0-9]+) cycles re-executed\\)"))) return -1;
  return std::stol(m[1]);
}

TEST(DebuggerReverse, ReverseStepReExecutesAtMostOneSnapshotIntervalAndEqualsGoingForward) {
  const CommandResult r = replayExec(standLog(), "goto 2500;reverse-step;print -full state;where");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "back at cycle 2499 (t = 2.499 s) from the snapshot after cycle 1999 (500 cycles "
                                 "re-executed)\ncycle 2499 phase holding\n"))
      << r.output;
  const long cost = reexecuted(r.output, "back at cycle 2499");
  EXPECT_GT(cost, 0) << r.output;
  EXPECT_LE(cost, 1000 + 1) << "more than one snapshot interval re-executed:\n" << r.output;
  EXPECT_TRUE(contains(r.output, "cycle 2499, t = 2.499 s, phase holding (index 2)\nlast stop: reverse-step 1\n"))
      << r.output;
  // The state it reaches is the one of going forward to that cycle.
  const CommandResult f = replayExec(standLog(), "goto 2499;print -full state");
  ASSERT_EQ(f.exit_code, 0) << f.output;
  const std::size_t at = r.output.find("state.");
  EXPECT_EQ(r.output.substr(at, r.output.find("cycle 2499, t =") - at), f.output.substr(f.output.find("state.")));
  // Many cycles back, and the errors at the log's start.
  const CommandResult many = replayExec(standLog(), "goto 2500;reverse-step 2000;reverse-step 501");
  EXPECT_EQ(many.exit_code, 1) << many.output;
  EXPECT_TRUE(contains(many.output, "back at cycle 500 (t = 0.500 s) from the first cycle (501 cycles re-executed)"))
      << many.output;
  EXPECT_TRUE(contains(many.output, "error: reverse-step 501: cycle 500 has only 500 cycles before it in the log"))
      << many.output;
  const CommandResult none = replayExec(standLog(), "reverse-step");
  EXPECT_EQ(none.exit_code, 1) << none.output;
  EXPECT_TRUE(contains(none.output, "error: no cycle has run yet: there is nothing before it")) << none.output;
}

TEST(DebuggerReverse, ReverseContinueStopsAtTheLatestEarlierBreakpointThenAtTheStart) {
  const CommandResult r = replayExec(standLog(),
                                     "break cycle 700;break cycle 2200;goto 2600;reverse-continue;reverse-continue;"
                                     "reverse-continue;reverse-continue");
  EXPECT_EQ(r.exit_code, 1) << r.output;  // the last one: nothing before the first cycle
  EXPECT_TRUE(contains(r.output, "stopped going back at breakpoint 2: cycle 2200 (cycle 2200, t = 2.200 s; ")) << r.output;
  EXPECT_TRUE(contains(r.output, "stopped going back at breakpoint 1: cycle 700 (cycle 700, t = 0.700 s; ")) << r.output;
  EXPECT_TRUE(contains(r.output, "no breakpoint fires and no watched value changes before cycle 700: at the first "
                                 "cycle 0"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "error: at the log's first cycle 0: there is nothing before it")) << r.output;
  // One scanned interval and the way back to the cycle found: at most two intervals here.
  EXPECT_LE(reexecuted(r.output, "stopped going back at breakpoint 2"), 2 * 1000 + 2) << r.output;
}

TEST(DebuggerReverse, WatchesStopInBothDirectionsAtTheSameCycles) {
  const CommandResult r = replayExec(standLog(), "watch phase;continue;continue;continue;reverse-continue;reverse-continue");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "watch out.phase: 0 -> 1 at cycle 500\ncycle 500 phase standing_up\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "watch out.phase: 1 -> 2 at cycle 2000\ncycle 2000 phase holding\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "end of the log after cycle 2999\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "stopped going back at watch out.phase: 1 -> 2 at cycle 2000 (")) << r.output;
  EXPECT_TRUE(contains(r.output, "stopped going back at watch out.phase: 0 -> 1 at cycle 500 (")) << r.output;
}

TEST(DebuggerReverse, ReverseFinishGoesToTheStartOfThisPhase) {
  const CommandResult r = replayExec(standLog(), "goto 2600;reverse-finish;reverse-finish;goto 1234;reverse-finish");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "at the start of phase holding: cycle 2000 (t = 2.000 s; ")) << r.output;
  EXPECT_TRUE(contains(r.output, "at the start of phase standing_up: cycle 500 (t = 0.500 s; ")) << r.output;
  // At the start already it stays.
  EXPECT_EQ(std::regex_search(r.output, std::regex("at the start of phase holding: cycle 2000 .*\\n.*\\nat the start of "
                                                   "phase holding: cycle 2000")),
            true)
      << r.output;
}

TEST(DebuggerBreakpoints, WhenIsTheEdgeWhileIsTheLevel) {
  const CommandResult edge = replayExec(standLog(), "break when tick >= 100 && tick < 300 || tick == 400;continue;"
                                                    "continue;continue;info breakpoints");
  ASSERT_EQ(edge.exit_code, 0) << edge.output;
  EXPECT_TRUE(contains(edge.output, "breakpoint 1: in.tick >= 100 && in.tick < 300 || in.tick == 400\n")) << edge.output;
  EXPECT_TRUE(contains(edge.output, "stopped at breakpoint 1: in.tick >= 100 && in.tick < 300 || in.tick == 400\n"
                                    "cycle 100 phase crouch\nstopped at breakpoint 1: in.tick >= 100 && in.tick < 300 "
                                    "|| in.tick == 400\ncycle 400 phase crouch\nend of the log after cycle 2999\n"))
      << edge.output;
  EXPECT_TRUE(contains(edge.output, "(edge: the cycle it becomes true), hit 2 times\n")) << edge.output;
  const CommandResult level = replayExec(standLog(), "break while tick >= 100;continue;continue;step 5;continue");
  ASSERT_EQ(level.exit_code, 0) << level.output;
  EXPECT_TRUE(contains(level.output, "breakpoint 1: while in.tick >= 100\n")) << level.output;
  EXPECT_TRUE(contains(level.output, "cycle 100 phase crouch\nstopped at breakpoint 1: while in.tick >= 100\ncycle 101 "
                                     "phase crouch\ncycle 106 phase crouch\nstopped at breakpoint 1: while in.tick >= "
                                     "100\ncycle 107 phase crouch\n"))
      << level.output;
  // Set where it already holds, `when` waits for it to become true again; `while` stops at once.
  const CommandResult held = replayExec(standLog(), "goto 150;break when tick > 100;continue");
  EXPECT_TRUE(contains(held.output, "end of the log after cycle 2999")) << held.output;
}

TEST(DebuggerBreakpoints, IgnoreCountsDeleteAndInfo) {
  const CommandResult r = replayExec(standLog(), "break while tick >= 100;ignore 1 3;continue;info breakpoints;"
                                                 "watch base.z;info breakpoints;delete 1;info breakpoints;ignore 1 2");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "breakpoint 1: the next 3 hits are ignored\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "stopped at breakpoint 1: while in.tick >= 100\ncycle 103 phase crouch\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "breakpoint 1: while in.tick >= 100 (level: every cycle it holds), hit 4 times\n"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "watch truth.base.position_m[2] = ")) << r.output;
  EXPECT_TRUE(contains(r.output, "deleted breakpoint 1\nwatch truth.base.position_m[2] = ")) << r.output;
  EXPECT_TRUE(contains(r.output, "error: no breakpoint 1")) << r.output;
}

TEST(DebuggerBreakpoints, BadExpressionsAreRejectedWithTheirColumn) {
  const CommandResult r = replayExec(standLog(), "break when base.pitch > ");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "error: the expression ends where a value is expected at column 14\n")) << r.output;
  const CommandResult e = replayExec(standLog(), "break when abs(base.pitch) > 0.3 && mpc.status = ok");
  EXPECT_EQ(e.exit_code, 1) << e.output;
  EXPECT_TRUE(contains(e.output, "error: '=' is no operator at column 37 (equality is '==')")) << e.output;
  const CommandResult b = runLocoman("replay " + standLog().string() + " --break 'when base.pich > 1' --exec continue");
  EXPECT_EQ(b.exit_code, 2) << b.output;
  EXPECT_TRUE(contains(b.output, "--break 'when base.pich > 1': no field 'base.pich' at column 1")) << b.output;
  // Enum and phase names in expressions.
  const CommandResult n = replayExec(standLog(), "break when phase == holding && mpc.status == optimal;continue");
  EXPECT_EQ(n.exit_code, 0) << n.output;
  EXPECT_TRUE(contains(n.output, "stopped at breakpoint 1: out.phase == holding && out.diag.mpc.last_status == "
                                 "optimal\ncycle 2000 phase holding\n"))
      << n.output;
}

// The case: the baseline with 8 kg falls; where did it go wrong? Five commands: stop when
// the pitch passes 0.3, then go back to where the MPC's manipulation force began to differ from
// the planner's, and print both.
TEST(DebuggerReverse, TheBaselinesEightKilogramFallIsExplainedInAtMostEightCommands) {
  const std::string differs =
      "abs(out.diag.mission.manipulation_force_world_n[2] - state.pipeline.published.force_on_robot_n[0].xyz[2]) > 1";
  const char* const commands[] = {"break when abs(base.pitch) > 0.3", "continue", "break when ", "reverse-continue",
                                  "print out.diag.mission.manipulation_force_world_n",
                                  "print state.pipeline.published.force_on_robot_n[0].xyz"};
  std::string script;
  for (const char* c : commands) script += std::string(script.empty() ? "" : ";") + c + (c == commands[2] ? differs : "");
  static_assert(sizeof commands / sizeof commands[0] <= 8, "at most 8 commands");
  const CommandResult r = replayExec(baselineFallLog(), script);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("stopped at breakpoint 1: abs\\(truth.base.rpy_rad\\[1\\]\\) > 0.3\n"
                                                        "cycle ([0-9]+) phase (lift|carry)\n")))
      << r.output;
  const long fall = std::stol(m[1]);
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("stopped going back at breakpoint 2: [^\n]*\\(cycle ([0-9]+), ")))
      << r.output;
  const long onset = std::stol(m[1]);
  EXPECT_LT(onset, fall);
  // There: the MPC got no manipulation force, the planner published one.
  EXPECT_TRUE(contains(r.output, "out.diag.mission.manipulation_force_world_n = [0, 0, 0]\n")) << r.output;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("state.pipeline.published.force_on_robot_n\\[0\\].xyz = "
                                                        "\\[-?0, -?0, (-[0-9.]+)\\]\n")))
      << r.output;
  EXPECT_LT(std::stod(m[1]), -1.0) << r.output;
  // It is where the difference begins: going forward from the start stops at the same cycle.
  const CommandResult f = replayExec(baselineFallLog(), "break when " + differs + ";continue");
  EXPECT_TRUE(contains(f.output, "\ncycle " + std::to_string(onset) + " phase lift\n")) << f.output;
}

}  // namespace
}  // namespace locoman
