// Record and replay of missions (`locoman run`): for config/missions/default.yaml
// and every shipped mission, two runs give byte-identical logs and
// `replay --verify` is identical over every cycle; the controller is rebuilt
// from the log header alone (the config files are moved away before the
// replay); goto N then step equals a replay from the start; a `--set` gain
// change and `diff`; a scripted debugger session on a mission log.

#include <gtest/gtest.h>

#include "support/program_runner.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "locoman/replay/debugger.hpp"
#include "locoman/replay/replay_session.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) { return test::freshTempDir("locoman_replay_missions", name); }

using test::readFile;
using test::runCommand;

std::string binary() { return LOCOMAN_BINARY; }

replay::ControllerRegistry registry() {
  replay::ControllerRegistry r;
  replay::addRuntimeControllers(r);
  return r;
}

/// `locoman run MISSION ARGS --out DIR`; the exit code is the mission's
/// outcome (0 or 1), which does not matter here: its log must be complete.
void runMission(const std::string& mission, const std::string& args, const fs::path& dir) {
  std::string out;
  const int rc = runCommand(binary() + " run " + mission + " " + args + " --out " + dir.string(), out);
  ASSERT_TRUE(rc == 0 || rc == 1) << out;
  ASSERT_TRUE(fs::exists(dir / "run.lmlog")) << out;
}

/// The number of cycles the run's summary reports.
std::uint64_t summaryTicks(const fs::path& dir) {
  const std::string s = readFile(dir / "summary.json");
  const std::size_t at = s.find("\"ticks\": ");
  if (at == std::string::npos) return 0;
  return std::stoull(s.substr(at + 9));
}

void expectEverySnapshotRestores(const replay::RunLogReader& r);

/// Two runs (the same command line, which the header holds), byte-identical
/// logs; `replay --verify` over every cycle.
void expectDeterministicAndVerified(const std::string& mission, const std::string& args, const std::string& name) {
  const fs::path d = tempDir(name);
  runMission(mission, args, d / "a");
  const std::string first = readFile(d / "a" / "run.lmlog");
  runMission(mission, args, d / "a");
  ASSERT_GT(first.size(), 10000u);
  EXPECT_TRUE(first == readFile(d / "a" / "run.lmlog")) << mission << ": the two runs' logs differ";
  std::string out;
  ASSERT_EQ(runCommand(binary() + " replay " + (d / "a" / "run.lmlog").string() + " --verify", out), 0) << out;
  // A line of its own (under ASan the output also holds the sanitizer's one-time swapcontext warning).
  EXPECT_NE(("\n" + out).find("\n" + std::to_string(summaryTicks(d / "a")) + " cycles replayed, identical\n"),
            std::string::npos)
      << mission << ": " << out;
  expectEverySnapshotRestores(replay::RunLogReader((d / "a" / "run.lmlog").string()));
}

std::vector<std::string> shippedMissions() {
  std::vector<std::string> v;
  for (const char* dir : {"config/missions", "config/missions/experiments"})
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string p = e.path().string();
      const std::string f = e.path().filename().string();
      // phase_defaults.yaml and experiments/plan.yaml are not missions.
      if (e.path().extension() == ".yaml" && f != "phase_defaults.yaml" && f != "plan.yaml") v.push_back(p);
    }
  std::sort(v.begin(), v.end());
  return v;
}

/// No field differs; prints the first few that do.
bool sameFields(const std::vector<replay::FlatField>& a, const std::vector<replay::FlatField>& b) {
  const std::vector<replay::FieldDifference> d = replay::differences(a, b);
  for (std::size_t i = 0; i < d.size() && i < 8; ++i)
    ADD_FAILURE() << d[i].path << ": " << d[i].a << " vs " << d[i].b;
  return d.empty();
}

/// goto N then 30 steps equal a replay from the first cycle, state included.
void expectGotoMatchesReplayFromStart(const replay::RunLogReader& log, std::uint64_t n) {
  const replay::ControllerRegistry reg = registry();
  replay::ReplaySession from_start(log, reg);
  while (from_start.nextCycle() <= n) ASSERT_TRUE(from_start.step());
  replay::ReplaySession jumped(log, reg);
  jumped.gotoCycle(n + 500);  // somewhere else first, then back
  const std::string how = jumped.gotoCycle(n);
  ASSERT_EQ(jumped.cycle(), n) << how;
  ASSERT_NE(jumped.state(), nullptr);
  EXPECT_NE(how.find("from the snapshot after cycle "), std::string::npos) << how;
  EXPECT_TRUE(sameFields(from_start.flatten(), jumped.flatten())) << how;
  for (int i = 0; i < 30; ++i) {
    ASSERT_TRUE(from_start.step());
    ASSERT_TRUE(jumped.step());
    EXPECT_TRUE(jumped.outputMatches()) << "cycle " << jumped.cycle() << " " << how;
  }
  EXPECT_TRUE(sameFields(from_start.flatten(), jumped.flatten())) << how;
}

/// From each snapshot (taken between planning cycles only:
/// MissionController::snapshotReady) a rebuilt controller reproduces every
/// logged output up to the next snapshot, so goto through any of them is exact.
void expectEverySnapshotRestores(const replay::RunLogReader& r) {
  const std::vector<std::uint64_t>& snaps = r.snapshotCycles();
  ASSERT_FALSE(snaps.empty());
  replay::ReplaySession s(r, registry());
  std::uint64_t checked = 0;
  for (std::size_t i = 0; i < snaps.size(); ++i) {
    if (!r.hasCycle(snaps[i] + 1)) break;
    const std::string how = s.gotoCycle(snaps[i] + 1);
    ASSERT_EQ(how, "from the snapshot after cycle " + std::to_string(snaps[i]));
    ASSERT_TRUE(s.outputMatches()) << "cycle " << s.cycle();
    ++checked;
    const std::uint64_t end = i + 1 < snaps.size() ? snaps[i + 1] : r.lastCycle();
    while (s.nextCycle() <= end && s.step()) {
      ++checked;
      ASSERT_TRUE(s.outputMatches()) << "from the snapshot after cycle " << snaps[i] << ": cycle " << s.cycle()
                                     << " differs";
    }
  }
  EXPECT_EQ(checked, r.lastCycle() - snaps.front());
}

/// The default mission's log, written once for the tests below.
class DefaultMission : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(tempDir("default"));
    runMission("config/missions/default.yaml", "", *dir_ / "a");
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path log() { return *dir_ / "a" / "run.lmlog"; }
  static fs::path* dir_;
};
fs::path* DefaultMission::dir_ = nullptr;

TEST_F(DefaultMission, LogsAreByteIdenticalAndReplayIdentically) {
  const std::string a = readFile(log());
  runMission("config/missions/default.yaml", "", *dir_ / "a");  // the same command line again
  EXPECT_TRUE(a == readFile(log()));
  const replay::RunLogReader r(log().string());
  EXPECT_FALSE(r.damaged()) << r.damage();
  EXPECT_TRUE(r.closed());
  EXPECT_EQ(r.header().controller, "mission");
  EXPECT_EQ(r.header().param("controller"), "locomanip");
  for (const char* role : {"mission", "phase_defaults", "robot", "locomotion", "mpc", "arm_driver", "planner", "pose",
                           "mission_controller", "motor"})
    EXPECT_TRUE(r.header().hasFile(role)) << role;
  // No --set: the texts are the files themselves.
  EXPECT_EQ(r.header().file("mission").text, readFile("config/missions/default.yaml"));
  EXPECT_EQ(r.header().file("mpc").text, readFile("config/controller/mpc.yaml"));
  const replay::VerifyReport v = replay::verifyLog(r, registry());
  EXPECT_TRUE(v.identical) << "diverges at cycle " << v.divergent_cycle;
  EXPECT_EQ(v.cycles, r.cycleCount());
  EXPECT_EQ(r.cycleCount(), summaryTicks(*dir_ / "a"));
  EXPECT_GT(r.cycleCount(), 10000u);
}

TEST_F(DefaultMission, ReplayNeedsNoConfigFileOnDisk) {
  // From a folder without config/: every text must come from the header.
  const fs::path elsewhere = tempDir("elsewhere");
  std::string out;
  ASSERT_EQ(runCommand("cd " + elsewhere.string() + " && " + binary() + " replay " + fs::absolute(log()).string() + " --verify",
                out),
            0)
      << out;
  EXPECT_NE(out.find(" cycles replayed, identical\n"), std::string::npos) << out;
}

TEST_F(DefaultMission, GotoThenStepEqualsReplayFromTheStart) {
  const replay::RunLogReader r(log().string());
  replay::ReplaySession s(r, registry());
  // Inside the lift (planner and pose optimisation running) and in the carry.
  const int lift = s.kind().phaseNumber("lift");
  ASSERT_GE(lift, 0);
  std::uint64_t lift_cycle = 0;
  for (std::uint64_t c = r.firstCycle(); r.hasCycle(c); ++c) {
    CycleOutput o;
    if (r.fullOutput(c, o) && o.phase == lift) {
      lift_cycle = c;
      break;
    }
  }
  ASSERT_GT(lift_cycle, 0u);
  expectGotoMatchesReplayFromStart(r, lift_cycle + 217);
  expectGotoMatchesReplayFromStart(r, lift_cycle + 4321);
}

TEST_F(DefaultMission, EverySnapshotRestoresTheControllerBitForBit) {
  const replay::RunLogReader r(log().string());
  ASSERT_GE(r.snapshotCycles().size(), 15u);
  replay::ReplaySession s(r, registry());
  const int lift = s.kind().phaseNumber("lift"), carry = s.kind().phaseNumber("carry");
  // Snapshots are taken between planning cycles only, also inside the manipulation phases.
  int in_manipulation = 0;
  for (std::uint64_t c : r.snapshotCycles()) {
    CycleOutput o;
    if (r.fullOutput(c, o) && (o.phase == lift || o.phase == carry)) ++in_manipulation;
  }
  EXPECT_GE(in_manipulation, 3);
  // Due every 1000 cycles (after cycle 999, 1999, ...), taken at the first idle tick from then on:
  // some fall later than due (a planning cycle was running).
  bool delayed = false;
  for (std::uint64_t c : r.snapshotCycles()) delayed = delayed || c % 1000 != 999;
  EXPECT_TRUE(delayed);
  expectEverySnapshotRestores(r);
}

TEST_F(DefaultMission, ScriptedDebuggerSession) {
  const replay::RunLogReader r(log().string());
  const replay::ControllerRegistry reg = registry();
  replay::ReplaySession s(r, reg);
  std::ostringstream out;
  replay::Debugger dbg(s, out);
  for (const char* c : {"break phase lift", "continue", "print phase", "print state.mission.phase", "step 150",
                        "print pipeline.published.planner.knot[0].force_on_object_n[2]",
                        "print state.pipeline.published.pose.knot[0].arm_q_rad", "print mpc.status",
                        "watch state.pipeline.diagnostics.cycles_published", "continue", "goto 3000",
                        "print state.mission.phase", "info"})
    dbg.execute(c);
  const std::string o = out.str();
  const int lift = s.kind().phaseNumber("lift");
  ASSERT_GE(lift, 0);
  // The lift's first cycle, from the log itself.
  std::uint64_t first = 0;
  for (std::uint64_t c = r.firstCycle(); r.hasCycle(c); ++c) {
    CycleOutput x;
    if (r.fullOutput(c, x) && x.phase == lift) {
      first = c;
      break;
    }
  }
  ASSERT_GT(first, 0u);
  const std::string l = std::to_string(lift);
  EXPECT_NE(o.find("stopped at breakpoint 1: phase lift (index " + std::to_string(lift) + ")\ncycle " +
                   std::to_string(first) + " phase lift\n"),
            std::string::npos)
      << o;
  EXPECT_NE(o.find("out.phase = " + l + " (lift)\n"), std::string::npos) << o;
  EXPECT_NE(o.find("state.mission.phase = " + l + " (lift)\n"), std::string::npos) << o;
  EXPECT_NE(o.find("cycle " + std::to_string(first + 150) + " phase lift\n"), std::string::npos) << o;
  // The planner's vertical force on the box holds it up: at least most of its weight.
  const std::string key = "state.pipeline.published.planner.knot[0].force_on_object_n[2] = ";
  const std::size_t at = o.find(key);
  ASSERT_NE(at, std::string::npos) << o;
  EXPECT_GT(std::stod(o.substr(at + key.size())), 20.0) << o;
  EXPECT_NE(o.find("state.pipeline.published.pose.knot[0].arm_q_rad = "), std::string::npos) << o;
  EXPECT_NE(o.find("out.diag.mpc.last_status = 0 (optimal)\n"), std::string::npos) << o;
  EXPECT_NE(o.find("watching state.pipeline.diagnostics.cycles_published = "), std::string::npos) << o;
  EXPECT_NE(o.find("watch state.pipeline.diagnostics.cycles_published: "), std::string::npos) << o;
  EXPECT_NE(o.find("reached cycle 3000 from the snapshot after cycle "), std::string::npos) << o;
  EXPECT_NE(o.find("cycle 3000 phase "), std::string::npos) << o;
  EXPECT_NE(o.find("controller mission, cycles 0.."), std::string::npos) << o;
  EXPECT_NE(o.find("config mission: config/missions/default.yaml\n"), std::string::npos) << o;
  EXPECT_NE(o.find("state: snapshotable\n"), std::string::npos) << o;

  // A condition on the controller's state, with a sub-phase name.
  replay::ReplaySession s2(r, reg);
  std::ostringstream out2;
  replay::Debugger dbg2(s2, out2);
  for (const char* c : {"break when state.mission.sub_phase == close", "continue", "print state.mission.sub_phase"})
    dbg2.execute(c);
  const std::string o2 = out2.str();
  EXPECT_NE(o2.find("stopped at breakpoint 1: state.mission.sub_phase == close\ncycle "), std::string::npos) << o2;
  EXPECT_NE(o2.find(" phase grasp\nstate.mission.sub_phase = 2 (close)\n"), std::string::npos) << o2;
}

TEST(ReplayMissions, EveryShippedMissionIsDeterministicAndReplaysIdentically) {
  const std::vector<std::string> missions = shippedMissions();
  ASSERT_GE(missions.size(), 6u);
  for (const std::string& m : missions) {
    if (m == "config/missions/default.yaml") continue;  // DefaultMission
    // 6 s of simulated time each keeps the suite short (every phase type still runs).
    std::string name = fs::path(m).stem().string();
    SCOPED_TRACE(m);
    expectDeterministicAndVerified(m, "--max-seconds 6", name);
  }
}

TEST(ReplayMissions, ASetGainChangeAndDiffFindTheFirstChangedOutput) {
  const fs::path d = tempDir("diff");
  runMission("config/missions/default.yaml", "--max-seconds 2", d / "a");
  runMission("config/missions/default.yaml", "--max-seconds 2 --set mpc.mpc.force_weight=2.0e-5", d / "b");
  const replay::RunLogReader a((d / "a" / "run.lmlog").string()), b((d / "b" / "run.lmlog").string());
  // The header holds the overridden text, and the replay of B uses it.
  EXPECT_NE(b.header().file("mpc").text.find("force_weight: 2.0e-5"), std::string::npos) << b.header().file("mpc").text;
  EXPECT_EQ(a.header().file("mpc").text.find("force_weight: 2.0e-5"), std::string::npos);
  EXPECT_TRUE(replay::verifyLog(b, registry()).identical);
  // Ground truth from the two logs directly.
  std::uint64_t first = 0;
  while (a.hasCycle(first) && a.outputHash(first) == b.outputHash(first)) ++first;
  ASSERT_TRUE(a.hasCycle(first));
  EXPECT_GT(first, 0u);  // the MPC does not run during the stand-up
  std::string out;
  ASSERT_EQ(runCommand(binary() + " diff " + (d / "a" / "run.lmlog").string() + " " + (d / "b" / "run.lmlog").string(), out),
            1)
      << out;
  EXPECT_NE(out.find("header: config 'mpc' differs"), std::string::npos) << out;
  EXPECT_EQ(out.find("header: config 'mission' differs"), std::string::npos) << out;
  EXPECT_NE(out.find("cycle " + std::to_string(first) + ": the outputs differ"), std::string::npos) << out;
  EXPECT_NE(out.find("  out.joints[0].tau_ff_nm: A "), std::string::npos) << out;
}

TEST(ReplayMissions, AMissionOverrideIsInTheHeaderText) {
  const fs::path d = tempDir("set_mission");
  runMission("config/missions/default.yaml", "--max-seconds 1 --set phases.3.lift_time_s=1.25", d / "a");
  const replay::RunLogReader r((d / "a" / "run.lmlog").string());
  const std::string& text = r.header().file("mission").text;
  EXPECT_EQ(text.rfind("# config/missions/default.yaml with --set phases.3.lift_time_s=1.25\n", 0), 0u) << text;
  EXPECT_NE(text.find("lift_time_s: 1.25"), std::string::npos) << text;
  EXPECT_TRUE(replay::verifyLog(r, registry()).identical);
}

TEST(ReplayMissions, AWorldFileOverrideIsInTheWorldText) {
  // open_door names its world file: world.* overrides go into that file's text.
  const fs::path d = tempDir("set_world");
  runMission("config/missions/open_door.yaml", "--max-seconds 1 --set world.door.width_m=0.85", d / "a");
  const replay::RunLogReader r((d / "a" / "run.lmlog").string());
  EXPECT_EQ(r.header().file("mission").text, readFile("config/missions/open_door.yaml"));
  const std::string& world = r.header().file("world").text;
  EXPECT_EQ(world.rfind("# config/world/door.yaml with --set door.width_m=0.85\n", 0), 0u) << world;
  EXPECT_TRUE(replay::verifyLog(r, registry()).identical);
}

TEST(ReplayMissions, OtherControllerVariantsReplayThroughTheirSnapshots) {
  // fixed_force has no object planner state (FixedForcePlanner keeps none).
  const fs::path d = tempDir("fixed_force");
  runMission("config/missions/experiments/e1_lift_3kg.yaml", "--controller fixed_force --max-seconds 5", d / "a");
  const replay::RunLogReader r((d / "a" / "run.lmlog").string());
  EXPECT_EQ(r.header().param("controller"), "fixed_force");
  const replay::VerifyReport v = replay::verifyLog(r, registry());
  EXPECT_TRUE(v.identical) << "diverges at cycle " << v.divergent_cycle;
  expectEverySnapshotRestores(r);
}

TEST(ReplayMissions, ARunStoppedBySigintClosesItsLog) {
  const fs::path d = tempDir("sigint");
  std::string out;
  // In real time the default mission takes 20 s; SIGINT after 2 s ends it after the current cycle.
  const int rc = runCommand("timeout --preserve-status -s INT 2 " + binary() +
                         " run config/missions/default.yaml --realtime --out " + d.string(),
                     out);
  EXPECT_EQ(rc, 1) << out;  // the mission did not finish
  EXPECT_NE(out.find("ABORTED"), std::string::npos) << out;
  const replay::RunLogReader log((d / "run.lmlog").string());
  EXPECT_FALSE(log.damaged()) << log.damage();
  EXPECT_TRUE(log.closed());
  EXPECT_EQ(log.endReason(), replay::EndReason::kStopped);
  EXPECT_GT(log.cycleCount(), 100u);
  EXPECT_LT(log.cycleCount(), 20000u);
  EXPECT_TRUE(replay::verifyLog(log, registry()).identical);
}

}  // namespace
}  // namespace locoman
