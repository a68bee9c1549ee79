// `locoman replay LOG --sim [--set PATH=VALUE]` (issue 22, item 5): the closed-loop what-if runs the
// recorded run again in the simulator from tick 0 (src/cli/sim_what_if.hpp). With no change it
// reproduces the recording bit for bit (and `locoman diff` agrees); with a changed gain the new run
// diverges at the cycle it reports (the one `diff` finds), and its log is whole (`replay --verify`);
// a config edited on disk since the run is reported, not compared.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/program_runner.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::readFile;
using test::runLocoman;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// The number after `marker` in `text` (-1 if absent).
long numberAfter(const std::string& text, const std::string& marker) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) return -1;
  return std::stol(text.substr(at + marker.size()));
}

class SimWhatIf : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::freshTempDir("locoman_sim_what_if", "suite");
    // The default mission, cut at 0.8 s (the stand-up): a recording of 800 cycles or so.
    const CommandResult r = runLocoman("run config/missions/default.yaml --max-seconds 0.8 --out " + (dir_ / "rec").string());
    ASSERT_TRUE(fs::exists(dir_ / "rec" / "run.lmlog")) << r.output;
  }
  static std::string log() { return (dir_ / "rec" / "run.lmlog").string(); }
  static fs::path dir_;
};
fs::path SimWhatIf::dir_;

TEST_F(SimWhatIf, NoChangeReproducesTheRecordingBitForBit) {
  const std::string out = (dir_ / "same").string();
  const CommandResult r = runLocoman("replay " + log() + " --sim --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "what-if --sim (closed loop: the simulator run again from tick 0 with the change): "
                                 "locoman run config/missions/default.yaml --max-seconds 0.8 --out " + out))
      << r.output;
  EXPECT_TRUE(contains(r.output, "the new run equals the recording: every input and output of ")) << r.output;
  const CommandResult d = runLocoman("diff " + log() + " " + out + "/run.lmlog");
  EXPECT_EQ(d.exit_code, 0) << d.output;
  EXPECT_TRUE(contains(d.output, "identical inputs and outputs")) << d.output;
}

TEST_F(SimWhatIf, AChangedGainDivergesWhereDiffSaysAndWritesAVerifiableLog) {
  const std::string out = (dir_ / "soft").string();
  const CommandResult r =
      runLocoman("replay " + log() + " --sim --set locomotion.start.stand_up_kp_nm_per_rad=120 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const long cycle = numberAfter(r.output, "the new run first differs from the recording at cycle ");
  ASSERT_GE(cycle, 0) << r.output;
  EXPECT_TRUE(contains(r.output, " fields differ (recorded -> what-if):\n") ||
              contains(r.output, " field differs (recorded -> what-if):\n"))
      << r.output;
  // The stand-up's joint PD acts from the first cycle: the outputs (the joints' gains) differ at once.
  EXPECT_LE(cycle, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "out.joints[")) << r.output;
  // `locoman diff` finds the same first cycle; the new log replays identically.
  const CommandResult d = runLocoman("diff " + log() + " " + out + "/run.lmlog");
  EXPECT_EQ(d.exit_code, 1) << d.output;
  EXPECT_EQ(numberAfter("\n" + d.output, "\ncycle "), cycle) << d.output;
  const CommandResult v = runLocoman("replay " + out + "/run.lmlog --verify");
  EXPECT_EQ(v.exit_code, 0) << v.output;
  // The new log's header holds the change.
  EXPECT_TRUE(contains(readFile(out + "/run.lmlog"), "stand_up_kp_nm_per_rad: 120"));
}

TEST_F(SimWhatIf, AConfigChangedOnDiskSinceTheRunIsReportedNotCompared) {
  // A recording of a mission copied to a folder of its own, then that file edited.
  const fs::path d = test::freshTempDir("locoman_sim_what_if", "edited");
  const fs::path mission = d / "mission.yaml";
  fs::copy_file("config/missions/default.yaml", mission);
  ASSERT_TRUE(fs::exists(mission));
  runLocoman("run " + mission.string() + " --max-seconds 0.3 --out " + (d / "rec").string());
  ASSERT_TRUE(fs::exists(d / "rec" / "run.lmlog"));
  std::string text = readFile(mission.string());
  const std::size_t at = text.find("lift_time_s: 1.5");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 16, "lift_time_s: 1.6");
  std::ofstream(mission.string()) << text;
  const CommandResult r = runLocoman("replay " + (d / "rec" / "run.lmlog").string() + " --sim --out " + (d / "new").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "the mission config (" + mission.string() + ") differs from the recording's")) << r.output;
  EXPECT_TRUE(contains(r.output, "not compared")) << r.output;
}

TEST_F(SimWhatIf, FromAndVerifyAreRefusedWithSim) {
  const CommandResult from = runLocoman("replay " + log() + " --sim --from 100 --out " + (dir_ / "x").string());
  EXPECT_EQ(from.exit_code, 2) << from.output;
  EXPECT_TRUE(contains(from.output, "runs again from tick 0")) << from.output;
  const CommandResult verify = runLocoman("replay " + log() + " --sim --verify");
  EXPECT_EQ(verify.exit_code, 2) << verify.output;
  const CommandResult out = runLocoman("replay " + log() + " --out " + (dir_ / "y").string());
  EXPECT_EQ(out.exit_code, 2) << out.output;
  // A change no config of the log takes is bad input: nothing runs.
  const CommandResult bad = runLocoman("replay " + log() + " --sim --set mpc.no_such_key=1 --out " + (dir_ / "z").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_FALSE(fs::exists(dir_ / "z" / "run.lmlog"));
  // The new run never goes into the recording's folder.
  const CommandResult own = runLocoman("replay " + log() + " --sim --out " + (dir_ / "rec").string());
  EXPECT_EQ(own.exit_code, 2) << own.output;
  EXPECT_TRUE(contains(own.output, "the recording's own folder")) << own.output;
}

}  // namespace
}  // namespace locoman
