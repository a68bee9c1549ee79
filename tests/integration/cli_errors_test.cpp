// The locoman program as a user meets it (issue 11): every defect class with
// its exact message and exit status (0 success, 1 the run failed, 2 bad
// input), run as a subprocess of the binary this build made.

#include <gtest/gtest.h>

#include "support/program_runner.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace {

using Result = locoman::test::CommandResult;
using locoman::test::readFile;

Result run(const std::string& args) { return locoman::test::runLocoman(args); }

// The one error line a bad-input command prints.
void expectBadInput(const std::string& args, const std::string& message) {
  const Result r = run(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  EXPECT_EQ(r.output, message + "\n") << args;
}

bool exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

std::string tempDir() {
  std::string t = ::testing::TempDir() + "locoman_cli_XXXXXX";
  EXPECT_NE(mkdtemp(&t[0]), nullptr);
  return t;
}

std::string writeVariant(const std::string& dir, const std::string& name, const std::string& from,
                         const std::string& find, const std::string& replace) {
  std::string text = readFile(from);
  const auto pos = text.find(find);
  EXPECT_NE(pos, std::string::npos) << find;
  if (pos != std::string::npos) text.replace(pos, find.size(), replace);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

class Cli : public ::testing::Test {
 protected:
  std::string dir = tempDir();
  std::string out = dir + "/out";
};

// 1. A duration below one tick is rejected, not run forever.
TEST_F(Cli, DurationShorterThanOneTick) {
  expectBadInput("stand --seconds 1e-9 --out " + out,
                 "locoman stand: error: --seconds 1e-9 is shorter than one tick of 0.001 s (allowed: [0.001, 3600] s)");
  expectBadInput("walk --seconds 0 --out " + out,
                 "locoman walk: error: --seconds 0 is shorter than one tick of 0.001 s (allowed: [0.001, 3600] s)");
  EXPECT_FALSE(exists(out));
}

// 2. No writes into the filesystem root or an unnamed folder.
TEST_F(Cli, BadOutputFolder) {
  expectBadInput("stand --seconds 1 --out ''", "locoman stand: error: --out '': an empty path is not an output folder");
  expectBadInput("walk --seconds 1 --out /",
                 "locoman walk: error: --out '/': refusing to write run outputs into the filesystem root");
  expectBadInput("stand --seconds 1 --out README.md", "locoman stand: error: --out 'README.md': README.md exists and is not a folder");
}

// 3. Non-finite and huge durations: one range for every command.
TEST_F(Cli, DurationRangeSharedByAllCommands) {
  expectBadInput("stand --seconds inf --out " + out,
                 "locoman stand: error: --seconds inf is longer than the longest run of 3600 s (allowed: [0.001, 3600] s)");
  expectBadInput("walk --seconds 1e7 --out " + out,
                 "locoman walk: error: --seconds 1e7 is longer than the longest run of 3600 s (allowed: [0.001, 3600] s)");
  expectBadInput("stand --seconds nan --out " + out, "locoman stand: error: --seconds expects a duration in seconds, got 'nan'");
  expectBadInput("sim-motor --can vcan0 --seconds -1",
                 "locoman sim-motor: error: --seconds -1 is shorter than one tick of 0.001 s (allowed: [0.001, 3600] s, "
                 "or 0 to run until stopped)");
}

// 4. A folder as a configuration file names the flag and the file.
TEST_F(Cli, FolderAsConfigurationFile) {
  expectBadInput("stand --seconds 1 --robot config/ --out " + out,
                 "locoman stand: error: --robot: config/: is a folder, expected a configuration file");
  expectBadInput("walk --seconds 1 --locomotion " + dir + "/missing.yaml --out " + out,
                 "locoman walk: error: --locomotion: " + dir + "/missing.yaml: cannot open configuration file: No such file or directory");
}

// 5. Duplicate keys, with both lines.
TEST_F(Cli, DuplicateYamlKey) {
  const std::string f = writeVariant(dir, "stand.yaml", "config/controller/stand.yaml", "  height_m: 0.38",
                                     "  height_m: 0.38\n  height_m: 0.30");
  expectBadInput("stand --seconds 1 --stand-config " + f + " --out " + out,
                 "locoman stand: error: " + f + ":8: key 'stand.height_m': duplicate key (first at line 7)");
}

// 6. One tick period; the driver's reply length against the motor's.
TEST_F(Cli, ConfigContradictingTheBaseTick) {
  const std::string f = writeVariant(dir, "stand.yaml", "config/controller/stand.yaml", "tick_rate_hz: 1000", "tick_rate_hz: 100");
  expectBadInput("stand --seconds 1 --stand-config " + f + " --out " + out,
                 "locoman stand: error: " + f +
                     ":2: key 'tick_rate_hz': is 100 but must be 1000: the controller, the simulator step and the CAN "
                     "bus all run at the one base tick of 1 ms (include/locoman/core/tick.hpp)");
  const std::string d = writeVariant(dir, "driver.yaml", "config/arm/driver.yaml", "reply_length: 8", "reply_length: 7");
  expectBadInput("walk --seconds 1 --arm-driver " + d + " --out " + out,
                 "locoman walk: error: " + d +
                     ": key 'reply_length': 7 bytes, but the motor model config/arm/motors/ak10-9.yaml has "
                     "firmware.reply_length 8 (the driver would reject every reply)");
}

// 7. Outputs never lie: a failed run leaves nothing stale; a too short walk is not ok.
TEST_F(Cli, FailedRunLeavesNoStaleOutputs) {
  ASSERT_EQ(run("stand --seconds 3 --out " + out).exit_code, 0);
  ASSERT_NE(readFile(out + "/summary.json").find("\"ok\": true"), std::string::npos);
  ASSERT_TRUE(exists(out + "/can.log"));
  const std::string f = writeVariant(dir, "stand.yaml", "config/controller/stand.yaml", "  height_m: 0.38", "  height_m: 5");
  // Bad input (issue 18, docs/cli.md): nothing ran, --out is not touched: the previous run's set stays whole.
  expectBadInput("stand --seconds 1 --stand-config " + f + " --out " + out,
                 "locoman stand: error: " + f + ":7: key 'stand.height_m': value 5 out of range [0.1, 1]");
  EXPECT_NE(readFile(out + "/summary.json").find("\"ok\": true"), std::string::npos);
  EXPECT_TRUE(exists(out + "/can.log"));
  EXPECT_TRUE(exists(out + "/timeseries.csv"));
  EXPECT_FALSE(exists(out + "/.can.log.partial"));
}

TEST_F(Cli, WalkShorterThanTheMetricsWindowIsNotOk) {
  const Result r = run("walk --seconds 2 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output.substr(0, 54), "walk: FAILED (run shorter than the metrics window), 20") << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_NE(s.find("\"ok\": false"), std::string::npos) << s;
  EXPECT_NE(s.find("\"mean_forward_speed_mps\": null"), std::string::npos) << s;
  EXPECT_NE(s.find("\"ok\": \"run too short: it ended before the metrics window starting at 2.5 s\""), std::string::npos) << s;
}

// 8. No silent clamping, no option that does nothing.
TEST_F(Cli, ClampedCommandsAndPushesAfterTheEnd) {
  expectBadInput("walk --vx 100 --seconds 4 --out " + out,
                 "locoman walk: error: --vx 100 is outside [-1.5, 1.5] (start.max_speed_mps in "
                 "config/controller/locomotion.yaml)");
  expectBadInput("walk --yaw-rate -3 --seconds 4 --out " + out,
                 "locoman walk: error: --yaw-rate -3 is outside [-2, 2] (start.max_yaw_rate_radps in "
                 "config/controller/locomotion.yaml)");
  expectBadInput("walk --push-n 50 --push-at-s 5 --seconds 4 --out " + out,
                 "locoman walk: error: --push-at-s 5 is outside [0, 4] (within --seconds)");
  expectBadInput("walk --push-n 50 --push-at-s 3.95 --push-duration-s 0.1 --seconds 4 --out " + out,
                 "locoman walk: error: the push (--push-at-s 3.95 + --push-duration-s 0.1) ends after the run (--seconds 4)");
}

// 9. Messages blame the right thing.
TEST_F(Cli, MessagesBlameTheRightThing) {
  expectBadInput("stand --seconds --out " + out,
                 "locoman stand: error: option --seconds needs a value (S), but the next argument is the option '--out' "
                 "(write --seconds=VALUE for a value starting with '--')");
  expectBadInput("stand --seconds 1 --seconds 2", "locoman stand: error: option --seconds given more than once");
  const std::string f = writeVariant(dir, "stand.yaml", "config/controller/stand.yaml", "joint_rad: [0.0, 1.25, -2.6]",
                                     "joint_rad: [0.0, 1.25, -3.5]");
  expectBadInput("stand --seconds 1 --stand-config " + f + " --out " + out,
                 "locoman stand: error: " + f +
                     ":4: key 'crouch.joint_rad': calf angle -3.5 rad (leg FR) is outside the robot's joint limits "
                     "[-2.775, -0.611] rad");
  expectBadInput("walk --start crouch --seconds 1 --stand-config " + f + " --out " + out,
                 "locoman walk: error: " + f +
                     ":4: key 'crouch.joint_rad': calf angle -3.5 rad (leg FR) is outside the robot's joint limits "
                     "[-2.775, -0.611] rad");
  const std::string deep = dir + "/deep.yaml";
  std::ofstream(deep) << "tick_rate_hz: 1000\ncrouch: " << std::string(80, '[') << std::string(80, ']') << "\n";
  const Result r = run("stand --seconds 1 --stand-config " + deep + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.output.substr(0, 22 + deep.size() + 17), "locoman stand: error: " + deep + ":2: key 'crouch[0") << r.output;
  EXPECT_NE(r.output.find("': nested deeper than 64 levels\n"), std::string::npos) << r.output;
}

// 10. Input size caps.
TEST_F(Cli, OversizedConfigurationFile) {
  const std::string big = dir + "/big.yaml";
  {
    std::ofstream f(big);
    f << "x:\n";
    for (int i = 0; i < 200000; ++i) f << "  k" << i << ": 1\n";
  }
  const long size = static_cast<long>(readFile(big).size());
  expectBadInput("stand --seconds 1 --stand-config " + big + " --out " + out,
                 "locoman stand: error: --stand-config: " + big + ": configuration file of " + std::to_string(size) +
                     " bytes is larger than the limit of 1048576 bytes");
}

// 11. One exit-code convention.
TEST_F(Cli, ExitCodes) {
  EXPECT_EQ(run("stand --help").exit_code, 0);
  EXPECT_EQ(run("--help").exit_code, 0);
  const Result none = run("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_EQ(none.output.substr(0, 35), "usage: locoman <command> [options] ");
  EXPECT_EQ(run("frobnicate").exit_code, 2);
  expectBadInput("arm --out " + out, "locoman arm: error: --can IFACE is required");
  expectBadInput("walk --bogus 1", "locoman walk: error: unknown option '--bogus' (see --help)");
  expectBadInput("walk 3", "locoman walk: error: unexpected argument '3' (options are --name VALUE; see --help)");
  const Result help = run("walk --help");
  EXPECT_NE(help.output.find("exit status: 0 success, 1 the run failed, 2 bad input (nothing ran)"), std::string::npos);
}

}  // namespace

// The mission command shares the mechanisms: validated --out and --max-seconds,
// the output writer (a bad mission after a good run leaves only a failed summary).
namespace {
TEST_F(Cli, RunSharesTheValidatedOptionsAndTheOutputWriter) {
  expectBadInput("run config/missions/default.yaml --out ''",
                 "locoman run: error: --out '': an empty path is not an output folder");
  expectBadInput("run config/missions/default.yaml --max-seconds 1e-9 --out " + out,
                 "locoman run: error: --max-seconds 1e-9 is shorter than one tick of 0.001 s (allowed: [0.001, 3600] "
                 "s, or 0 for the default (see --help))");
  // 0.5 s ends in the first phase: the mission has not succeeded (exit 1), the outputs are complete.
  ASSERT_EQ(run("run config/missions/default.yaml --max-seconds 0.5 --out " + out).exit_code, 1);
  EXPECT_NE(readFile(out + "/summary.json").find("\"success\": false"), std::string::npos);
  EXPECT_TRUE(exists(out + "/view.json"));
  EXPECT_TRUE(exists(out + "/can.log"));
  EXPECT_TRUE(exists(out + "/timeseries.csv"));
  expectBadInput("run config/missions/default.yaml --set phases.0.bogus=1 --out " + out,
                 "locoman run: error: config/missions/default.yaml (--set phases.0.bogus=1): key 'phases[0].bogus': "
                 "unknown key");
  // Bad input (issue 18, docs/cli.md): read before --out is opened, so the previous run's set stays whole.
  EXPECT_NE(readFile(out + "/summary.json").find("\"success\": false"), std::string::npos);
  EXPECT_TRUE(exists(out + "/view.json"));
  EXPECT_TRUE(exists(out + "/can.log"));
  EXPECT_TRUE(exists(out + "/timeseries.csv"));
}
}  // namespace
