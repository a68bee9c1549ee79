// The replay debugger as a tool scripts can trust (issue 18, items 11, 12,
// 13 and 18): a script's exit status says whether its commands worked and
// the replay matched; numbers are range-checked; no underflowed cycle
// numbers, no megabyte echoes, no blocking on a FIFO; `break phase NAME`
// stops at every phase of that name; `break when` accepts every path of the
// schema; enums print and parse by name; docs/replay.md's record tables are
// the build's own.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "locoman/replay/codec.hpp"
#include "support/debugger_logs.hpp"
#include "support/program_runner.hpp"
#include "support/run_log_bytes.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::readFile;
using test::runCommand;
using test::runLocoman;

fs::path tempDir(const std::string& name) { return test::freshTempDir("locoman_replay_debugger", name); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// A 0.5 s stand run's log, written once for the suite (exit code 1: too
/// short to reach the holding phase, which does not matter here).
const fs::path& standLog() {
  static const fs::path log = [] {
    const fs::path d = tempDir("stand");
    const CommandResult r = runLocoman("stand --seconds 0.5 --out " + (d / "out").string());
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
    EXPECT_TRUE(fs::exists(d / "out" / "run.lmlog")) << r.output;
    return d / "out" / "run.lmlog";
  }();
  return log;
}

/// A short mission with two phases of one name: stand, wait 0.2 s, stand
/// (the default mission's configs and world), its log written once.
const fs::path& twoStandsLog() {
  static const fs::path log = [] {
    const fs::path d = tempDir("two_stands");
    std::string mission = readFile("config/missions/default.yaml");
    mission = mission.substr(0, mission.find("\nphases:")) +
              "\nphases:\n  - type: stand\n  - type: wait\n    duration_s: 0.2\n  - type: stand\n";
    std::ofstream(d / "two_stands.yaml") << mission;
    const CommandResult r = runLocoman("run " + (d / "two_stands.yaml").string() + " --out " + (d / "out").string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return d / "out" / "run.lmlog";
  }();
  return log;
}

using test::replayExec;

// --- item 11: exit status, ranges, messages

TEST(ReplayDebuggerScripts, AScriptThatWorksExitsZero) {
  const CommandResult r = replayExec(standLog(), "step 3;print tick;info");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "in.tick = 2\n")) << r.output;
}

TEST(ReplayDebuggerScripts, AFailingExecCommandExitsOneAndStopsTheScript) {
  const CommandResult r = replayExec(standLog(), "step 1;frobnicate;step 5");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "error: unknown command 'frobnicate'")) << r.output;
  EXPECT_TRUE(contains(r.output, "command 2 'frobnicate' failed")) << r.output;
  EXPECT_FALSE(contains(r.output, "cycle 5 phase")) << "the command after the failure ran:\n" << r.output;
}

TEST(ReplayDebuggerScripts, ABadCommandOnAPipedStdinExitsOne) {
  const CommandResult r = runCommand("printf 'step 2\\nprint no.such.field\\nstep 5\\n' | " +
                                     std::string(LOCOMAN_BINARY) + " replay " + standLog().string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "error: no field 'no.such.field'")) << r.output;
  EXPECT_TRUE(contains(r.output, "command 2 'print no.such.field' failed")) << r.output;
  const CommandResult ok =
      runCommand("printf 'step 2\\nprint tick\\n' | " + std::string(LOCOMAN_BINARY) + " replay " + standLog().string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

/// The log with one output hash changed (its block's checksum fixed up): a
/// replay differs from it there.
fs::path logWithAWrongOutputHash() {
  std::string bytes = readFile(standLog().string());
  const fs::path out = tempDir("diverge") / "run.lmlog";
  // In the first cycles block, the 11th output hash record (records: u8 type, u8 version, u16
  // length, bytes; docs/replay.md), then the block's checksum recomputed.
  for (const test::LogBlock& blk : test::logBlocks(bytes)) {
    if (blk.type != replay::BlockType::kCycles) continue;
    std::size_t r = blk.offset + replay::kBlockHeaderBytes;
    int hashes = 0;
    while (r < blk.offset + blk.size - replay::kBlockTrailerBytes) {
      const std::uint16_t len = test::logField<std::uint16_t>(bytes, r + 2);
      if (static_cast<replay::RecordType>(static_cast<std::uint8_t>(bytes[r])) == replay::RecordType::kOutputHash &&
          len == 8 && ++hashes == 11) {
        bytes[r + 4] = static_cast<char>(bytes[r + 4] ^ 0x5a);
        break;
      }
      r += 4 + len;
    }
    test::resealLogBlock(bytes, blk.offset);
    break;
  }
  std::ofstream(out, std::ios::binary) << bytes;
  return out;
}

TEST(ReplayDebuggerScripts, ADivergenceMakesTheScriptExitOne) {
  const fs::path log = logWithAWrongOutputHash();
  const CommandResult r = replayExec(log, "step 50;print tick");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, ": the replayed output differs from the log\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "locoman replay: the replayed output differs from the log at cycle ")) << r.output;
  // The commands after it still ran (a divergence is a finding, not a bad command).
  EXPECT_TRUE(contains(r.output, "in.tick = 49\n")) << r.output;
}

TEST(ReplayDebuggerScripts, BreakPhaseOfAnIndexTheLogDoesNotHaveIsRejected) {
  const CommandResult r = replayExec(standLog(), "break phase 99;continue");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "error: no phase 99 in this log (phases: 0 crouch, 1 standing_up, 2 holding)"))
      << r.output;
  EXPECT_FALSE(contains(r.output, "end of the log")) << r.output;
  // As a --break spec it is bad input: nothing runs.
  const CommandResult b = runLocoman("replay " + standLog().string() + " --break 'phase 99' --exec continue");
  EXPECT_EQ(b.exit_code, 2) << b.output;
  EXPECT_TRUE(contains(b.output, "--break 'phase 99': no phase 99 in this log")) << b.output;
  EXPECT_FALSE(contains(b.output, "end of the log")) << b.output;
  const CommandResult ok = replayExec(standLog(), "break phase 0;continue");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(contains(ok.output, "stopped at breakpoint 1: phase crouch (index 0)\ncycle 0 phase crouch\n"))
      << ok.output;
}

TEST(ReplayDebuggerScripts, LargeNumbersAreRejectedNotWrapped) {
  const CommandResult r = replayExec(standLog(), "goto 99999999999999999999");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "error: goto N: '99999999999999999999' is too large")) << r.output;
  EXPECT_FALSE(contains(r.output, "18446744073709551615")) << r.output;
  const CommandResult past = replayExec(standLog(), "goto 18446744073709551615");
  EXPECT_EQ(past.exit_code, 1) << past.output;
  EXPECT_TRUE(contains(past.output, "not in the log (the log holds cycles 0..499)")) << past.output;
  const CommandResult neg = replayExec(standLog(), "step -1");
  EXPECT_EQ(neg.exit_code, 1) << neg.output;
  EXPECT_TRUE(contains(neg.output, "error: step N: '-1' is not a whole number")) << neg.output;
  const CommandResult cycle = replayExec(standLog(), "break cycle 123456789012");
  EXPECT_EQ(cycle.exit_code, 1) << cycle.output;
  EXPECT_TRUE(contains(cycle.output, "break cycle 123456789012: not in the log (the log holds cycles 0..499)"))
      << cycle.output;
}

TEST(ReplayDebuggerScripts, ALogWithNoReadableCycleNamesNoUnderflowedCycle) {
  // Only the header block (24 bytes of block header, the payload, 8 of checksum).
  std::string bytes = readFile(standLog().string());
  std::uint32_t payload = 0;
  std::memcpy(&payload, bytes.data() + 8, 4);
  const fs::path cut = tempDir("no_cycle") / "run.lmlog";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, 24 + payload + 8);
  for (const char* script : {"step", "continue", "goto 0", "info", "break cycle 0"}) {
    const CommandResult r = replayExec(cut, script);
    EXPECT_FALSE(contains(r.output, "18446744073709551615")) << script << ":\n" << r.output;
    EXPECT_FALSE(contains(r.output, "unexpected")) << script << ":\n" << r.output;
  }
  const CommandResult go = replayExec(cut, "goto 0");
  EXPECT_EQ(go.exit_code, 1) << go.output;
  EXPECT_TRUE(contains(go.output, "goto 0: not in the log (the log holds no readable cycle)")) << go.output;
  const CommandResult step = replayExec(cut, "step");
  EXPECT_TRUE(contains(step.output, "end of the log: it holds no readable cycle\n")) << step.output;
}

TEST(ReplayDebuggerScripts, ErrorMessagesDoNotEchoAHugeLine) {
  const fs::path d = tempDir("huge_line");
  const std::string huge(3 << 20, 'x');
  std::ofstream(d / "script.txt") << "step 1\n" << huge << "\nprint " << huge << "\n";
  const CommandResult r =
      runCommand(std::string(LOCOMAN_BINARY) + " replay " + standLog().string() + " < " + (d / "script.txt").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_LT(r.output.size(), 2000u) << r.output.substr(0, 2000);
  EXPECT_TRUE(contains(r.output, "error: unknown command '" + std::string(80, 'x') + "...'"))
      << r.output.substr(0, 2000);
}

TEST(ReplayDebuggerScripts, ANamedPipeIsRefusedNotWaitedOn) {
  const fs::path d = tempDir("fifo");
  const fs::path fifo = d / "run.lmlog";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  // `timeout` ends a hang with 124: the test fails instead of blocking.
  for (const std::string& args :
       {"replay " + fifo.string() + " --exec info", "replay " + fifo.string() + " --verify"}) {
    const CommandResult r = runCommand("timeout 20 " + std::string(LOCOMAN_BINARY) + " " + args + " < /dev/null");
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "cannot read " + fifo.string() + ": not a regular file (a named pipe"))
        << args << ": " << r.output;
  }
}

// --- item 12: break phase NAME at every phase of that name; break when on a list's element

TEST(ReplayDebuggerPhases, BreakPhaseNameStopsAtEveryPhaseOfThatNameAndSaysWhich) {
  const CommandResult r = replayExec(twoStandsLog(), "break phase stand;continue;continue;print phase;continue");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "breakpoint 1: phase stand (phase indices 0, 2)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "stopped at breakpoint 1: phase stand (index 0)\ncycle 0 phase stand\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "stopped at breakpoint 1: phase stand (index 2)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "out.phase = 2 (stand)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "end of the log after cycle ")) << r.output;
}

TEST(ReplayDebuggerPhases, TheDefaultMissionsFinalStandIsHitByName) {
  const fs::path d = tempDir("default_mission");
  const CommandResult run = runLocoman("run config/missions/default.yaml --out " + (d / "out").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const CommandResult r = replayExec(d / "out" / "run.lmlog", "break phase stand;continue;continue;print phase");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "breakpoint 1: phase stand (phase indices 0, 7)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "stopped at breakpoint 1: phase stand (index 0)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "stopped at breakpoint 1: phase stand (index 7)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "out.phase = 7 (stand)\n")) << r.output;
}

TEST(ReplayDebuggerPhases, BreakWhenOnAnElementOfAStillEmptyListIsAccepted) {
  // No phase has ended at the start: outcomes is empty, but the schema has its elements.
  const CommandResult r = replayExec(
      twoStandsLog(),
      "break when state.mission.outcomes[1].outcome == succeeded;continue;print state.mission.outcomes[1].phase");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "breakpoint 1: state.mission.outcomes[1].outcome == succeeded\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "stopped at breakpoint 1: state.mission.outcomes[1].outcome == succeeded\n"))
      << r.output;
  EXPECT_TRUE(contains(r.output, "state.mission.outcomes[1].phase = 1 (wait)\n")) << r.output;
  EXPECT_FALSE(contains(r.output, "end of the log")) << r.output;
  // A path the schema does not have fails the script before `continue` runs to the end.
  for (const char* bad : {"state.mission.outcomes[64].outcome", "state.mission.outcomes[0].nonsense",
                          "state.mission.outcomes[x].outcome"}) {
    const CommandResult b = replayExec(twoStandsLog(), std::string("break when ") + bad + " == 1;continue");
    EXPECT_EQ(b.exit_code, 1) << bad << ": " << b.output;
    EXPECT_TRUE(contains(b.output, std::string("error: no field '") + bad + "'")) << b.output;
    EXPECT_FALSE(contains(b.output, "end of the log")) << b.output;
  }
}

// --- item 13: enums by name, from the one table beside each enum

TEST(ReplayDebuggerEnums, EnumsPrintAndParseByName) {
  const CommandResult r =
      replayExec(twoStandsLog(),
                 "break when state.mission.status == succeeded;continue;print state.mission.status;print "
                 "state.mission.stop_reason;"
                 "print out.diag.mission.status;print out.gripper;print truth.objects[0].source;print state.request.arm;"
                 "print state.mission.outcomes[0].kind;print out.diag.loco.gait;print out.diag.arm.state");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "stopped at breakpoint 1: state.mission.status == succeeded\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "state.mission.status = 2 (succeeded)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "state.mission.stop_reason = 0 (none)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "out.diag.mission.status = 2 (succeeded)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "out.gripper = 1 (open)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "truth.objects[0].source = 1 (ground_truth)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "state.request.arm = 0 (hold)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "state.mission.outcomes[0].kind = 0 (stand)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "out.diag.loco.gait = 0 (stand)\n")) << r.output;
  EXPECT_TRUE(contains(r.output, "out.diag.arm.state = ")) << r.output;
  // Every name of an enum parses, the sub-phases past push too; a name of no value does not.
  const CommandResult p = replayExec(twoStandsLog(),
                                     "break when state.mission.status == failed;"
                                     "break when state.mission.sub_phase == reach_push;"
                                     "break when state.mission.stop_reason == fall_pitch;"
                                     "break when out.diag.mpc.last_status != ok");
  EXPECT_EQ(p.exit_code, 0) << p.output;
  EXPECT_TRUE(contains(p.output, "breakpoint 1: state.mission.status == failed\n")) << p.output;
  EXPECT_TRUE(contains(p.output, "breakpoint 2: state.mission.sub_phase == reach_push\n")) << p.output;
  EXPECT_TRUE(contains(p.output, "breakpoint 3: state.mission.stop_reason == fall_pitch\n")) << p.output;
  const CommandResult bad = replayExec(twoStandsLog(), "break when state.mission.status == fell_over");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_TRUE(contains(bad.output, "error: cannot read 'fell_over' as a value of state.mission.status")) << bad.output;
}

TEST(ReplayDebuggerEnums, EveryEnumFieldOfTheRecordsHasItsNames) {
  for (const auto& schema : {replay::inputSchema(), replay::outputSchema()})
    for (const replay::SchemaField& f : schema)
      if (std::string(f.type) == "enum") {
        EXPECT_GT(f.names.count, 1) << f.path;
        for (std::int32_t v = 0; v < f.names.count; ++v) EXPECT_STRNE(f.names.name(v), "") << f.path << " " << v;
      }
  bool sub_phase = false;
  for (const replay::SchemaField& f : replay::outputSchema())
    if (f.path == "out.diag.mission.sub_phase") {
      sub_phase = true;
      EXPECT_EQ(f.names.value("reach_push"), 7);
      EXPECT_STREQ(f.names.name(5), "crack_door");
    }
  EXPECT_TRUE(sub_phase);
}

// --- item 18: the docs' record tables are the schema's

TEST(ReplayDebuggerDocs, TheRecordTablesOfDocsReplayMdAreTheSchemas) {
  const std::string doc = readFile("docs/replay.md");
  const std::string begin = "<!-- record tables: generated by `locoman replay --fields`, begin -->\n";
  const std::string end = "<!-- record tables: end -->";
  const std::size_t b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos) << "docs/replay.md lost its record tables' begin marker";
  ASSERT_NE(e, std::string::npos) << "docs/replay.md lost its record tables' end marker";
  const std::string tables = doc.substr(b + begin.size(), e - b - begin.size());
  const CommandResult r = runLocoman("replay --fields");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(tables, r.output) << "docs/replay.md's record tables differ from `locoman replay --fields`: paste its "
                                 "output between the markers";
  EXPECT_EQ(r.output, replay::recordTablesMarkdown());
  // The fields the stale tables lacked.
  for (const char* field : {"`in.command.pause`", "`in.objects[4].source`", "`in.door.angle_rad`",
                            "`out.diag.mission.status`", "`out.arm_command.q_des_rad`"})
    EXPECT_TRUE(contains(tables, field)) << field;
}

TEST(ReplayDebuggerDocs, ViewHelpAndDocsSayRunWritesViewJson) {
  const CommandResult r = runLocoman("view --help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "(written by stand, walk and run)")) << r.output;
  EXPECT_TRUE(contains(r.output, "(--out of stand, walk or run)")) << r.output;
  EXPECT_TRUE(contains(readFile("docs/viewer.md"), "and `locoman run` (missions) attach it and write `DIR/view.json`"));
}

}  // namespace
}  // namespace locoman
