// Finding one's way in a run log (issue 22, items 3-5): fields with types,
// units and value names; completion of commands and paths; compact printing;
// goto by time and by phase; where; traces of any path to CSV, in the
// debugger and from export; what-if replays with a changed parameter.

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "locoman/replay/controller_registry.hpp"
#include "locoman/replay/debugger.hpp"
#include "locoman/replay/replay_session.hpp"
#include "locoman/replay/run_log_reader.hpp"
#include "support/debugger_logs.hpp"
#include "support/program_runner.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::readFile;
using test::runLocoman;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::size_t lines(const std::string& text) {
  std::size_t n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

fs::path dir(const std::string& name) { return test::freshTempDir("locoman_debugger_discover", name); }

const fs::path& standLog() { return test::standLog3s(); }
const fs::path& baselineLog() { return test::baseline8kgFallLog(); }
using test::replayExec;

TEST(DebuggerDiscover, FieldsListPathsWithTypesUnitsAndNames) {
  const CommandResult r = replayExec(baselineLog(), "fields base;fields mission.stop_reason;fields phase;fields");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "truth.base.position_m[0..2]  f64  m\ntruth.base.rpy_rad[0..2]  f64  rad\n"
                                 "truth.base.velocity_mps[0..2]  f64  m/s\ntruth.base.omega_radps[0..2]  f64  rad/s\n"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "state.mission.stop_reason  enum  {none start success timeout fall_height fall_roll fall_pitch ")) << r.output;
  EXPECT_TRUE(contains(r.output, "out.phase  i32  {stand grasp lift carry place release done safe_stop}\n")) << r.output;
  // Arrays of records folded, and the plan's knots listed although no plan exists at the start.
  EXPECT_TRUE(contains(r.output, "state.pipeline.published.force_on_robot_n[0..9].xyz[0..2]  f64  N\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "in.can_rx.size  list (at most 16)\nin.can_rx[*].id  u32\n")) << r.output;
  const CommandResult bad = replayExec(baselineLog(), "fields no.such");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_TRUE(contains(bad.output, "error: no field under 'no.such' (fields in, fields out, fields state)")) << bad.output;
}

TEST(DebuggerDiscover, PrintIsCompactUnlessFull) {
  const CommandResult r = replayExec(baselineLog(), "goto 2300;print truth.base;print state.pipeline.published;"
                                                    "print -full state.pipeline.published.force_on_robot_n");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // A vector on one line.
  EXPECT_TRUE(contains(r.output, "\ntruth.base.rpy_rad = [")) << r.output;
  EXPECT_FALSE(contains(r.output, "truth.base.rpy_rad[1] = ")) << r.output;
  // An array of records: two elements shown, the rest counted.
  EXPECT_TRUE(contains(r.output, "state.pipeline.published.force_on_robot_n[1].xyz = [")) << r.output;
  EXPECT_TRUE(contains(r.output, "state.pipeline.published.force_on_robot_n[2..]: 8 more elements, 24 fields (print "
                                 "-full state.pipeline.published)\n"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "state.pipeline.published.planner.task = 0 (lift)\n")) << r.output;  // enum names
  // -full: every element.
  EXPECT_TRUE(contains(r.output, "state.pipeline.published.force_on_robot_n[9].xyz = [")) << r.output;
  const std::string compact = r.output.substr(0, r.output.find("state.pipeline.published.force_on_robot_n[9]"));
  EXPECT_LT(lines(compact), 150u) << "the published plan printed in full without -full";
}

TEST(DebuggerDiscover, GotoBySecondsAndPhaseAndWhere) {
  const CommandResult r = replayExec(standLog(), "goto 0.25s;where;goto phase holding;goto 2.9995s;goto phase holding;"
                                                 "where");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "reached cycle 250 from the first cycle\ncycle 250 phase crouch\n"
                                 "cycle 250, t = 0.250 s, phase crouch (index 0)\nlast stop: goto 0.25s\n"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "reached cycle 2000 (t = 2.000 s), the first of phase holding (")) << r.output;
  EXPECT_TRUE(contains(r.output, "reached cycle 3000") == false) << r.output;
  EXPECT_TRUE(contains(r.output, "cycle 2000, t = 2.000 s, phase holding (index 2)\nlast stop: goto phase holding\n"))
      << r.output;
  const CommandResult past = replayExec(standLog(), "goto 3.5s");
  EXPECT_EQ(past.exit_code, 1) << past.output;
  EXPECT_TRUE(contains(past.output, "error: goto 3.5s: not in the log (the log holds cycles 0..2999), times "
                                    "0.000..2.999 s"))
      << past.output;
  const CommandResult bad = replayExec(standLog(), "goto phase flying");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_TRUE(contains(bad.output, "error: unknown phase 'flying'")) << bad.output;
}

TEST(DebuggerDiscover, CompletionOfCommandsPathsAndNames) {
  const replay::RunLogReader log(standLog().string());
  replay::ControllerRegistry reg;
  replay::addRuntimeControllers(reg);
  replay::ReplaySession s(log, reg);
  std::ostringstream out;
  replay::Debugger dbg(s, out);
  EXPECT_EQ(dbg.complete("rev", true),
            (std::vector<std::string>{"reverse-continue", "reverse-finish", "reverse-step"}));
  EXPECT_EQ(dbg.complete("wh", true), (std::vector<std::string>{"where"}));
  // A component at a time.
  EXPECT_EQ(dbg.complete("truth.ba", false), (std::vector<std::string>{"truth.base."}));
  const std::vector<std::string> base = dbg.complete("truth.base.", false);
  EXPECT_NE(std::find(base.begin(), base.end(), "truth.base.rpy_rad["), base.end());
  EXPECT_NE(std::find(base.begin(), base.end(), "truth.base.valid"), base.end());
  EXPECT_EQ(dbg.complete("truth.base.rpy", false), (std::vector<std::string>{"truth.base.rpy_rad", "truth.base.rpy_rad["}));
  EXPECT_EQ(dbg.complete("truth.base.rpy_rad[", false), (std::vector<std::string>{"truth.base.rpy_rad[0]", "truth.base.rpy_rad[1]",
                                                                               "truth.base.rpy_rad[2]"}));
  // Aliases, phase names and the words after break.
  const std::vector<std::string> b = dbg.complete("base.p", false);
  EXPECT_NE(std::find(b.begin(), b.end(), "base.pitch"), b.end());
  EXPECT_EQ(dbg.complete("hold", false), (std::vector<std::string>{"holding"}));
  EXPECT_EQ(dbg.complete("whe", false), (std::vector<std::string>{"when"}));
}

TEST(DebuggerDiscover, TraceWritesAnyPathOverCyclesToCsv) {
  const fs::path d = dir("trace");
  const std::string csv = (d / "pitch.csv").string();
  const CommandResult r = replayExec(standLog(), "trace base.pitch phase state.arm.phase_ticks --from 0.498s --to 502 "
                                                 "--csv " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "traced 3 paths over 5 cycles (498..502) to " + csv)) << r.output;
  const std::string t = readFile(csv);
  EXPECT_EQ(t.substr(0, t.find('\n')), "cycle,time_s,truth.base.rpy_rad[1],out.phase,state.arm.phase_ticks");
  EXPECT_EQ(lines(t), 6u) << t;
  EXPECT_TRUE(contains(t, "\n499,0.499,")) << t;
  EXPECT_TRUE(contains(t, ",0,")) << t;   // crouch
  EXPECT_TRUE(contains(t, "\n500,0.500,")) << t;
  // From export, the same mechanism.
  const std::string csv2 = (d / "export.csv").string();
  const CommandResult e = runLocoman("export " + standLog().string() + " --trace base.pitch,phase,state.arm.phase_ticks "
                                     "--from 498 --to 0.502s --csv " + csv2);
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_TRUE(contains(e.output, "export: 5 cycles, 3 paths -> " + csv2)) << e.output;
  EXPECT_EQ(readFile(csv2), t);
  const CommandResult bad = runLocoman("export " + standLog().string() + " --trace base.pich --csv " + csv2 + ".x");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_TRUE(contains(bad.output, "--trace: no field 'base.pich'")) << bad.output;
  EXPECT_FALSE(fs::exists(csv2 + ".x"));
}

TEST(DebuggerWhatIf, AChangedParameterReportsTheFirstCycleAndFieldsThatDiffer) {
  // The baseline's log replayed with the loco-manipulation controller: the lift is where they part.
  const CommandResult r = runLocoman("replay " + baselineLog().string() + " --set controller=locomanip");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "what-if --set controller=locomanip (open loop: the logged inputs)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "the outputs first differ from the recording at cycle ")) << r.output;
  EXPECT_TRUE(contains(r.output, ", phase lift, ")) << r.output;
  EXPECT_TRUE(contains(r.output, " (recorded -> what-if):\n  out.")) << r.output;
  // A key the file does not have, a file the log does not have: bad input.
  const CommandResult w = runLocoman("replay " + standLog().string() + " --set stand.nosuch_key=1");
  EXPECT_EQ(w.exit_code, 2) << w.output;
  EXPECT_TRUE(contains(w.output, "key 'nosuch_key': unknown key")) << w.output;
  const CommandResult none = runLocoman("replay " + standLog().string() + " --set nosuch.key=1");
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_TRUE(contains(none.output, "--set nosuch.key=1: no config of this log is named 'nosuch'")) << none.output;
  // With --exec the debugger runs on the changed controller and stops where it differs.
  const CommandResult dbg =
      runLocoman("replay " + baselineLog().string() + " --set controller=locomanip --exec 'continue;where'");
  EXPECT_EQ(dbg.exit_code, 1) << dbg.output;  // a script whose replay differs from the log exits 1
  EXPECT_TRUE(contains(dbg.output, "phase lift (output DIFFERS from the log)\n")) << dbg.output;
}

TEST(DebuggerWhatIf, AConfigValueFromASnapshotOnAndTheSameValueChangesNothing) {
  const CommandResult same = runLocoman("replay " + standLog().string() + " --set stand.stand.height_m=0.38 --from 1500");
  ASSERT_EQ(same.exit_code, 0) << same.output;
  EXPECT_TRUE(contains(same.output, "what-if --set stand.stand.height_m=0.38 (open loop: the logged inputs, from the "
                                    "snapshot before cycle 1500)\n2000 cycles replayed: every output equals the "
                                    "recording\n"))
      << same.output;
  const CommandResult lower = runLocoman("replay " + standLog().string() + " --set stand.stand.height_m=0.36 --from 1500");
  ASSERT_EQ(lower.exit_code, 0) << lower.output;
  EXPECT_TRUE(contains(lower.output, "the outputs first differ from the recording at cycle 1000 (t = 1.000 s, phase "
                                     "standing_up, 1 cycles replayed)\n"))
      << lower.output;
  EXPECT_TRUE(contains(lower.output, "  out.joints[1].q_des_rad: ")) << lower.output;
  const CommandResult bad = runLocoman("replay " + standLog().string() + " --set stand.stand.height_m=0.36 --from x");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_TRUE(contains(bad.output, "--from 'x': not a cycle of the log (cycles 0..2999)")) << bad.output;
}

}  // namespace
}  // namespace locoman
