// Issue 18, the rest of items 17, 19 and 7, each with its exit code and message:
// - 17: a world or phase_defaults text stored in a run log that does not load
//   is named "the world config stored in LOG (from PATH)", never as the file
//   on disk (the replay does not read it from there);
// - 19: a `run` cut by --max-seconds while the mission still runs ends like an
//   operator abort: the last frames the controller put on the arm bus are the
//   disable sequence (zero command, exit motor mode), acknowledged, and the
//   summary still says max_seconds_reached; the log still verifies;
// - 7: a file that cannot be created inside an output folder already open (the
//   CAN log, the run log) is a failure of the run (exit 1) naming the path and
//   the errno text, not bad input.

#include <gtest/gtest.h>

#include "support/motor_frames.hpp"
#include "support/program_runner.hpp"
#include "support/run_log_bytes.hpp"

#include <sys/mount.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "locoman/arm/mit_protocol.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/replay/codec.hpp"
#include "locoman/replay/log_format.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::readFile;

CommandResult run(const std::string& args) { return test::runLocoman(args); }

// --- 17. Configs stored in the log are named as such.

/// A copy of `log` whose header block (the first, at byte 0) has `from` replaced by `to` (same length).
std::string withHeaderEdit(const std::string& log, const std::string& from, const std::string& to,
                           const std::string& name) {
  std::string b = readFile(log);
  EXPECT_EQ(from.size(), to.size());
  const std::size_t pos = b.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos == std::string::npos) return "";
  EXPECT_EQ(b.find(from, pos + 1), std::string::npos) << "'" << from << "' is not unique in the log";
  EXPECT_EQ(static_cast<replay::BlockType>(test::logField<std::uint16_t>(b, 4)), replay::BlockType::kHeader);
  EXPECT_LT(pos, replay::kBlockHeaderBytes + test::logField<std::uint32_t>(b, 8)) << "not in the header block";
  b.replace(pos, from.size(), to);
  test::resealLogBlock(b, 0);
  const std::string p = (fs::path(log).parent_path() / (name + ".lmlog")).string();
  std::ofstream(p, std::ios::binary) << b;
  return p;
}

TEST(CliLeftovers, StoredWorldAndPhaseDefaultsThatDoNotLoadAreNamedAsStoredInTheLog) {
  const fs::path dir = test::freshTempDir("locoman_cli_leftovers", "stored_world");
  // open_door names its world file (config/world/door.yaml); a short cut run is enough for a header.
  const CommandResult r = run("run config/missions/open_door.yaml --max-seconds 0.2 --out " + (dir / "run").string());
  ASSERT_EQ(r.exit_code, 1) << r.output;
  const std::string good = (dir / "run" / "run.lmlog").string();
  ASSERT_EQ(run("replay " + good + " --verify").exit_code, 0);

  const std::string world = withHeaderEdit(good, "mass_kg: 25.0", "mass_kg: -5.0", "bad_world");
  ASSERT_FALSE(world.empty());
  const CommandResult w = run("replay " + world + " --verify");
  EXPECT_EQ(w.exit_code, 2) << w.output;
  EXPECT_NE(w.output.find("the world config stored in " + world + " (from config/world/door.yaml)"),
            std::string::npos)
      << w.output;
  EXPECT_EQ(w.output.find("config/world/door.yaml:"), std::string::npos) << "named as the file on disk\n" << w.output;

  const std::string defaults =
      withHeaderEdit(good, "max_consecutive_solver_failures: 10", "max_consecutive_solver_failures: -1", "bad_defaults");
  ASSERT_FALSE(defaults.empty());
  const CommandResult d = run("replay " + defaults + " --verify");
  EXPECT_EQ(d.exit_code, 2) << d.output;
  EXPECT_NE(d.output.find("the phase_defaults config stored in " + defaults +
                          " (from config/missions/phase_defaults.yaml)"),
            std::string::npos)
      << d.output;
  EXPECT_EQ(d.output.find("config/missions/phase_defaults.yaml:"), std::string::npos)
      << "named as the file on disk\n" << d.output;
}

// --- 19. A run cut by --max-seconds disables the arm motor.

/// The data of the frames the controller sent to the motor (id 001) in a candump log, in order.
TEST(CliLeftovers, ARunCutByMaxSecondsEndsLikeAnAbortWithTheArmMotorDisabled) {
  const std::string out = test::freshTempDir("locoman_cli_leftovers", "max_seconds").string() + "/out";
  const CommandResult r = run("run config/missions/default.yaml --max-seconds 2 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("mission default: STOPPED at --max-seconds after 2.00 s"), std::string::npos) << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_EQ(test::jsonString(s, "status"), "max_seconds_reached") << s;
  const std::string reason = test::jsonString(s, "reason");
  EXPECT_EQ(reason.rfind("max_seconds_reached: the --max-seconds limit of 2 s was reached while phase 1 'approach' "
                         "(approach) was still running; then stopped as an operator abort: the arm motor disabled at t=",
                         0),
            0u)
      << s;
  EXPECT_NE(s.find("\"aborted\": false"), std::string::npos) << s;
  EXPECT_NE(s.find("\"outcome\": \"interrupted\", \"reason\": \"max_seconds_reached\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"arm_exit_acknowledged\": true"), std::string::npos) << s;

  // The last two frames to the motor: the zero command, then exit motor mode (FD).
  const std::vector<std::string> to_motor = test::framesToMotor(readFile(out + "/can.log"));
  ASSERT_GE(to_motor.size(), 2u);
  EXPECT_EQ(to_motor.back(), test::kExitMotorModeHex);
  EXPECT_EQ(to_motor[to_motor.size() - 2], test::zeroCommandHex());

  // The abort is an input of the cycle like Ctrl-C's: the log replays bit for bit, every cycle.
  const CommandResult v = run("replay " + out + "/run.lmlog --verify");
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find(" cycles replayed, identical\n"), std::string::npos) << v.output;
}

// --- 7. A file of an open output folder that cannot be created fails the run.

/// A tmpfs with room for `inodes` inodes at `where` (root only); unmounted by the destructor.
class FewInodes {
 public:
  FewInodes(const std::string& where, int inodes) : where_(where) {
    fs::create_directories(where);
    const std::string options = "size=1m,nr_inodes=" + std::to_string(inodes);
    mounted_ = ::mount("tmpfs", where.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  ~FewInodes() {
    if (mounted_) ::umount2(where_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }

 private:
  std::string where_;
  bool mounted_ = false;
};

TEST(CliLeftovers, AnOutputFileThatCannotBeCreatedInTheOpenFolderFailsTheRun) {
  const std::string dir = test::freshTempDir("locoman_cli_leftovers", "create").string();
  {
    // Room for the folder and its lock file only: the CAN log (the first file a run creates) cannot be.
    const std::string out = dir + "/can";
    FewInodes disk(out, 2);
    if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
    const CommandResult r = run("stand --seconds 0.5 --out " + out);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output.rfind("locoman stand: run failed: candump: cannot create '" + out +
                                 "/.can.log.partial': No space left on device\n",
                             0),
              0u)
        << r.output;
  }
  {
    // One more: the run log is the file that cannot be created.
    const std::string out = dir + "/log";
    FewInodes disk(out, 3);
    ASSERT_TRUE(disk.mounted());
    const CommandResult r = run("stand --seconds 0.5 --out " + out);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_EQ(r.output, "locoman stand: run failed: cannot create " + out +
                            "/.run.lmlog.partial: No space left on device\n");
    // The folder says the run failed (the CAN log's partial file removed made room for it).
    const std::string s = readFile(out + "/summary.json");
    EXPECT_NE(s.find("\"failed\": true"), std::string::npos) << s;
    EXPECT_FALSE(fs::exists(out + "/.can.log.partial"));
  }
}

}  // namespace
}  // namespace locoman
