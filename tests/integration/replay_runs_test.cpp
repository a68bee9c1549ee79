// Record and replay of whole simulated runs: stand, walk (through the
// locoman program) and the simulated arm bench. Two runs give byte-identical
// logs; replay --verify is identical over every cycle; goto N then step gives
// the state of a replay from the start; diff finds the first cycle a changed
// MPC gain changes the output; a scripted debugger session; a damaged log of
// a real run replays up to its last good cycle (with --allow-damaged).

#include <gtest/gtest.h>

#include "support/program_runner.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "hil/arm_bench_replay.hpp"
#include "hil/sim_arm_bench.hpp"
#include "locoman/replay/debugger.hpp"
#include "locoman/replay/replay_session.hpp"
#include "locoman/runtime/stand_controller.hpp"
#include "sim/stand_scenario.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) { return test::freshTempDir("locoman_replay_runs", name); }

using test::readFile;
using test::runCommand;

replay::ControllerRegistry registry() {
  replay::ControllerRegistry r;
  replay::addRuntimeControllers(r);
  hil::addArmBenchController(r);
  return r;
}

bool sameFields(const std::vector<replay::FlatField>& a, const std::vector<replay::FlatField>& b) {
  return replay::differences(a, b).empty();
}

/// goto N then a few steps equal a replay from the first cycle.
void expectGotoMatchesReplayFromStart(const replay::RunLogReader& log, std::uint64_t n) {
  const replay::ControllerRegistry reg = registry();
  replay::ReplaySession from_start(log, reg);
  while (from_start.nextCycle() <= n) ASSERT_TRUE(from_start.step());
  replay::ReplaySession jumped(log, reg);
  const std::string how = jumped.gotoCycle(n);
  if (jumped.state()) {
    EXPECT_NE(how.find("snapshot"), std::string::npos) << how;
  }
  ASSERT_EQ(jumped.cycle(), n);
  EXPECT_TRUE(sameFields(from_start.flatten(), jumped.flatten()));
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(from_start.step());
    ASSERT_TRUE(jumped.step());
    EXPECT_TRUE(jumped.outputMatches());
  }
  EXPECT_TRUE(sameFields(from_start.flatten(), jumped.flatten()));
}

sim::StandScenarioOptions standOptions(const fs::path& log) {
  sim::StandScenarioOptions o;
  o.seconds = 2.5;
  o.run_log_path = log.string();
  o.command_line = "replay_runs_test stand";
  return o;
}

TEST(ReplayRuns, StandLogsAreByteIdenticalAndReplayIdentically) {
  const fs::path d = tempDir("stand");
  sim::runStandScenario(standOptions(d / "a.lmlog"));
  sim::runStandScenario(standOptions(d / "b.lmlog"));
  const std::string a = readFile(d / "a.lmlog");
  ASSERT_GT(a.size(), 100000u);
  EXPECT_EQ(a, readFile(d / "b.lmlog"));

  const replay::RunLogReader log((d / "a.lmlog").string());
  EXPECT_FALSE(log.damaged()) << log.damage();
  EXPECT_EQ(log.cycleCount(), 2500u);
  EXPECT_EQ(log.snapshotCycles().size(), 2u);
  const replay::VerifyReport v = replay::verifyLog(log, registry());
  EXPECT_TRUE(v.identical);
  EXPECT_EQ(v.cycles, 2500u);
  expectGotoMatchesReplayFromStart(log, 1777);
}

TEST(ReplayRuns, ScriptedDebuggerSessionOnAStandRun) {
  const fs::path d = tempDir("stand_dbg");
  sim::runStandScenario(standOptions(d / "run.lmlog"));
  const replay::RunLogReader log((d / "run.lmlog").string());
  const StandConfig cfg = loadStandConfig("config/controller/stand.yaml");
  const auto settle = static_cast<std::uint64_t>(std::llround(cfg.settle_time_s * cfg.tick_rate_hz));
  const replay::ControllerRegistry reg = registry();
  replay::ReplaySession s(log, reg);
  std::ostringstream out;
  replay::Debugger dbg(s, out);
  for (const char* c : {"break phase standing_up", "continue", "print base.pitch", "step 10", "print phase",
                        "goto 2100", "print state.arm.state", "watch base.z", "step 2", "info"})
    dbg.execute(c);
  const std::string o = out.str();
  SimTruth in;
  log.truth(settle, in);
  replay::FieldValue pitch;
  pitch.d = in.base.rpy_rad[1];
  EXPECT_NE(o.find("cycle " + std::to_string(settle) + " phase standing_up\n"), std::string::npos) << o;
  EXPECT_NE(o.find("truth.base.rpy_rad[1] = " + pitch.text() + "\n"), std::string::npos) << o;
  EXPECT_NE(o.find("cycle " + std::to_string(settle + 10) + " phase standing_up\n"), std::string::npos) << o;
  EXPECT_NE(o.find("out.phase = 1 (standing_up)\n"), std::string::npos) << o;
  EXPECT_NE(o.find("reached cycle 2100 from the snapshot after cycle 1999\ncycle 2100 phase holding\n"),
            std::string::npos)
      << o;
  EXPECT_NE(o.find("state.arm.state = 2 (enabled)\n"), std::string::npos) << o;
  EXPECT_NE(o.find("watching truth.base.position_m[2] = "), std::string::npos) << o;
  EXPECT_NE(o.find("controller stand, cycles 0..2499 (2500), 2 snapshots, closed: completed"), std::string::npos)
      << o;
}

TEST(ReplayRuns, SimArmBenchLogsAreByteIdenticalAndReplayIdentically) {
  const fs::path d = tempDir("arm");
  hil::SimArmBenchOptions o;
  o.run_log_path = (d / "a.lmlog").string();
  const hil::SimArmBenchResult r = hil::runSimArmBench(o);
  EXPECT_TRUE(r.succeeded);
  o.run_log_path = (d / "b.lmlog").string();
  hil::runSimArmBench(o);
  EXPECT_EQ(readFile(d / "a.lmlog"), readFile(d / "b.lmlog"));
  const replay::RunLogReader log((d / "a.lmlog").string());
  EXPECT_FALSE(log.damaged()) << log.damage();
  EXPECT_EQ(log.cycleCount(), r.ticks);
  const replay::VerifyReport v = replay::verifyLog(log, registry());
  EXPECT_TRUE(v.identical);
  EXPECT_EQ(v.cycles, r.ticks);
  expectGotoMatchesReplayFromStart(log, 5432);
}

std::string binary() { return LOCOMAN_BINARY; }

TEST(ReplayRuns, WalkCliLogsVerifyAndDiffFindsTheFirstChangedOutput) {
  const fs::path d = tempDir("walk");
  // 1.6 s ends before the walk's metrics window: exit 1 (run failed, README), its outputs complete.
  const std::string walk = binary() + " walk --seconds 1.6 --vx 0.3 ";
  std::string out;
  ASSERT_EQ(runCommand(walk + "--out " + (d / "a").string(), out), 1) << out;
  fs::copy_file(d / "a" / "run.lmlog", d / "first.lmlog");
  ASSERT_EQ(runCommand(walk + "--out " + (d / "a").string(), out), 1) << out;
  EXPECT_EQ(readFile(d / "first.lmlog"), readFile(d / "a" / "run.lmlog"));

  ASSERT_EQ(runCommand(binary() + " replay " + (d / "a" / "run.lmlog").string() + " --verify", out), 0) << out;
  EXPECT_EQ(out, "1600 cycles replayed, identical\n");
  {
    // The walking controller's state is in its snapshots (CoreController::visitState).
    const replay::RunLogReader log((d / "a" / "run.lmlog").string());
    EXPECT_EQ(log.snapshotCycles().size(), 1u);
    expectGotoMatchesReplayFromStart(log, 1234);
  }

  // The same run with one MPC gain changed (the force weight alpha).
  std::string mpc = readFile("config/controller/mpc.yaml");
  const std::string from = "force_weight: 1.0e-5";
  ASSERT_NE(mpc.find(from), std::string::npos);
  mpc.replace(mpc.find(from), from.size(), "force_weight: 2.0e-5");
  std::ofstream((d / "mpc.yaml").string()) << mpc;
  ASSERT_EQ(runCommand(walk + "--mpc " + (d / "mpc.yaml").string() + " --out " + (d / "b").string(), out), 1) << out;

  // Ground truth from the two logs directly: the first cycle whose output hash differs.
  const replay::RunLogReader a((d / "a" / "run.lmlog").string()), b((d / "b" / "run.lmlog").string());
  std::uint64_t first = 0;
  while (a.hasCycle(first) && a.outputHash(first) == b.outputHash(first)) ++first;
  // The MPC first runs when balancing starts (after stand_up_s = 1 s): before, the gain cannot matter.
  EXPECT_EQ(first, 1000u);
  ASSERT_EQ(runCommand(binary() + " diff " + (d / "a" / "run.lmlog").string() + " " + (d / "b" / "run.lmlog").string(), out),
            1)
      << out;
  EXPECT_NE(out.find("header: config 'mpc' differs"), std::string::npos) << out;
  EXPECT_NE(out.find("cycle " + std::to_string(first) + ": the outputs differ"), std::string::npos) << out;
  EXPECT_NE(out.find("  out.joints[0].tau_ff_nm: A "), std::string::npos) << out;
  EXPECT_EQ(out.find("in."), std::string::npos) << out;  // inputs identical up to there
}

TEST(ReplayRuns, DamagedStandLogReplaysUpToItsLastGoodCycle) {
  const fs::path d = tempDir("damaged");
  sim::runStandScenario(standOptions(d / "run.lmlog"));
  const std::string full = readFile(d / "run.lmlog");
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::size_t> cut(full.size() / 10, full.size() - 1);
  for (int i = 0; i < 4; ++i) {
    const std::size_t n = cut(rng);
    std::ofstream((d / "cut.lmlog").string(), std::ios::binary) << full.substr(0, n);
    const replay::RunLogReader log((d / "cut.lmlog").string());
    ASSERT_TRUE(log.damaged());
    std::string out;
    // A damaged log never verifies (exit 1, tests/integration/damaged_log_test.cpp); --allow-damaged
    // accepts its readable prefix.
    ASSERT_EQ(runCommand(binary() + " replay " + (d / "cut.lmlog").string() + " --verify", out), 1) << out;
    ASSERT_EQ(runCommand(binary() + " replay " + (d / "cut.lmlog").string() + " --verify --allow-damaged", out), 0)
        << out;
    EXPECT_NE(out.find("read up to cycle " + std::to_string(log.lastCycle()) + ", the last good one"),
              std::string::npos)
        << out;
    EXPECT_NE(out.find(std::to_string(log.cycleCount()) + " cycles replayed, identical"), std::string::npos) << out;
  }
  std::string flipped = full;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x01);
  std::ofstream((d / "flip.lmlog").string(), std::ios::binary) << flipped;
  const replay::RunLogReader log((d / "flip.lmlog").string());
  EXPECT_NE(log.damage().find("checksum mismatch"), std::string::npos) << log.damage();
  EXPECT_TRUE(replay::verifyLog(log, registry()).identical);
  EXPECT_GT(log.cycleCount(), 1000u);
}

TEST(ReplayRuns, ARunStoppedBySigintClosesItsLog) {
  const fs::path d = tempDir("sigint");
  std::string out;
  // SIGINT after 3 s of a 10-minute run: the run ends after the current cycle.
  const int rc = runCommand("timeout --preserve-status -s INT 3 " + binary() + " stand --seconds 600 --out " + d.string(), out);
  EXPECT_EQ(rc, 1) << out;  // run failed (exit 1): it did not run its time
  const replay::RunLogReader log((d / "run.lmlog").string());
  EXPECT_FALSE(log.damaged()) << log.damage();
  EXPECT_TRUE(log.closed());
  EXPECT_EQ(log.endReason(), replay::EndReason::kStopped);
  EXPECT_GT(log.cycleCount(), 100u);
  EXPECT_LT(log.cycleCount(), 600000u);
  EXPECT_TRUE(replay::verifyLog(log, registry()).identical);
}

TEST(ReplayRuns, ExportWritesEveryCycle) {
  const fs::path d = tempDir("export");
  sim::runStandScenario(standOptions(d / "run.lmlog"));
  std::string out;
  ASSERT_EQ(runCommand(binary() + " export " + (d / "run.lmlog").string() + " --csv " + (d / "run.csv").string(), out), 0)
      << out;
  std::ifstream csv((d / "run.csv").string());
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("in.tick,in.q_rad[0],", 0), 0u) << header.substr(0, 80);
  EXPECT_NE(header.find(",out.diag.arm.replies_missed,"), std::string::npos);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2500);
  ASSERT_EQ(runCommand(binary() + " export " + (d / "run.lmlog").string() + " --candump " + (d / "can.log").string(), out), 0)
      << out;
  // Every tick the arm driver sends one frame and (after the first) gets one reply.
  const std::string can = readFile(d / "can.log");
  EXPECT_EQ(std::count(can.begin(), can.end(), '\n'), 2 * 2500 - 1);
  EXPECT_EQ(can.rfind("(0000000000.000000) can0 ", 0), 0u) << can.substr(0, 60);
}

}  // namespace
}  // namespace locoman
