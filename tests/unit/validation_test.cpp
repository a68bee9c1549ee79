// Issue 18, items 9 and 16: nonsense that used to be accepted silently is
// rejected by the one loader or parser of each input (exit 2, nothing ran),
// and a YAML syntax error is reported at its line, saying what is unclosed.
// Through the program where the command line is involved.

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <string>

#include "locoman/arm/arm_trajectory.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"
#include "support/program_runner.hpp"

namespace locoman {
namespace {

using test::CommandResult;
using test::readFile;
using test::runLocoman;

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string yamlError(const std::string& text) {
  return errorOf([&] { ConfigNode::loadString(text, "t.yaml"); });
}

/// The 1-based line of the first `needle` in `text`.
int lineOf(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  int line = 1;
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

std::string write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

/// The default mission with its phase list replaced by `phases` (YAML list items).
std::string missionWithPhases(const std::string& phases) {
  const std::string text = readFile("config/missions/default.yaml");
  const auto at = text.find("\nphases:\n");
  EXPECT_NE(at, std::string::npos);
  return text.substr(0, at) + "\nphases:\n" + phases;
}

class Validation : public ::testing::Test {
 protected:
  std::string dir = test::freshTempDir("locoman_validation", ::testing::UnitTest::GetInstance()->current_test_info()->name()).string();
  std::string out = dir + "/out";
  /// Runs locoman; expects exit 2 and `message` in the output.
  void expectBadInput(const std::string& args, const std::string& message) {
    const CommandResult r = runLocoman(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\nexpected: " << message << "\ngot: " << r.output;
  }
};

// --- 16: syntax errors at their line, naming what is unclosed --------------

TEST(YamlSyntax, UnclosedFlowListIsReportedAtItsBracket) {
  EXPECT_EQ(yamlError("a: [[[\n"),
            "t.yaml:1: YAML syntax error: unclosed '[' (no matching ']'; the parser stopped at line 2: "
            "end of sequence flow not found)");
  EXPECT_EQ(yamlError("x: 1\ny: [1, 2,\n  3\nz: 4\n"),
            "t.yaml:2: YAML syntax error: unclosed '[' (no matching ']'; the parser stopped at line 4: "
            "end of sequence flow not found)");
  // The innermost unclosed one.
  EXPECT_EQ(yamlError("x: 1\na: {b: [1,\n  2, {c: 3\nd: 4\n"),
            "t.yaml:3: YAML syntax error: unclosed '{' (no matching '}'; the parser stopped at line 4: "
            "end of map flow not found)");
}

TEST(YamlSyntax, UnclosedQuoteIsReportedAtItsLine) {
  EXPECT_EQ(yamlError("name: x\nconfigs: \"abc\nphases: []\n"),
            "t.yaml:2: YAML syntax error: unclosed double quote (the \" opened on this line is never closed: "
            "the string would run to the end of the text)");
  EXPECT_EQ(yamlError("name: 'it''s\nb: 1\n"),
            "t.yaml:1: YAML syntax error: unclosed single quote (the ' opened on this line is never closed: "
            "the string would run to the end of the text)");
  EXPECT_EQ(yamlError("a: [1, \"x\n"),
            "t.yaml:1: YAML syntax error: unclosed double quote (the \" opened on this line is never closed: "
            "the string would run to the end of the text)");
  EXPECT_EQ(yamlError("a: 1\nb: !!str \"x\n"),
            "t.yaml:2: YAML syntax error: unclosed double quote (the \" opened on this line is never closed: "
            "the string would run to the end of the text)");
  // Closed quotes (escapes, doubled single quotes, across lines) are fine.
  EXPECT_EQ(yamlError("a: \"x\\\"y\"\nb: 'it''s'\nc: \"two\n  lines\"\n"), "(no error)");
}

TEST(YamlSyntax, StructuralProblemsStillNamedWhenTheSyntaxIsFine) {
  EXPECT_EQ(yamlError("a: 1\na: 2\n"), "t.yaml:2: key 'a': duplicate key (first at line 1)");
  // ... but a later syntax error wins over a structural problem before it.
  EXPECT_EQ(yamlError("a: 1\na: 2\nb: [1\n"),
            "t.yaml:3: YAML syntax error: unclosed '[' (no matching ']'; the parser stopped at line 4: "
            "end of sequence flow not found)");
}

TEST_F(Validation, ProgramReportsTheUnclosedQuoteOfAConfigFile) {
  std::string robot = readFile("config/robot/aliengo.yaml");
  const auto at = robot.find("\n", robot.find("name:"));
  robot.insert(at + 1, "note: \"unclosed\n");
  const std::string path = write(dir + "/robot.yaml", robot);
  expectBadInput("stand --seconds 0.1 --robot " + path + " --out " + out,
                 path + ":" + std::to_string(lineOf(robot, "note:")) + ": YAML syntax error: unclosed double quote");
}

// --- 9: silently accepted nonsense --------------------------------------------

TEST_F(Validation, MissionDurationShorterThanOneTick) {
  const std::string text = missionWithPhases("  - type: wait\n    duration_s: 0.0004\n    timeout_s: 5\n");
  const std::string m = write(dir + "/m.yaml", text);
  expectBadInput("run " + m + " --out " + out,
                 m + ":" + std::to_string(lineOf(text, "duration_s: 0.0004")) +
                     ": key 'phases[0].duration_s': 0.0004 s is shorter than one tick (0.001 s): durations are "
                     "counted in whole ticks; give 0 or at least 0.001 s");
  // A tunable duration, through an override: named by the override.
  expectBadInput("run config/missions/default.yaml --set phases.0.settle_time_s=0.0002 --out " + out,
                 "config/missions/default.yaml (--set phases.0.settle_time_s=0.0002): key "
                 "'phases[0].settle_time_s': 0.0002 s is shorter than one tick (0.001 s)");
}

TEST_F(Validation, MissionStandConfigIsChecked) {
  std::string text = readFile("config/missions/default.yaml");
  const std::string from = "stand: config/controller/stand.yaml";
  text.replace(text.find(from), from.size(), "stand: config/controller/no-such-stand.yaml");
  const std::string m = write(dir + "/m.yaml", text);
  expectBadInput("run " + m + " --out " + out,
                 m + ":" + std::to_string(lineOf(text, "no-such-stand")) +
                     ": key 'configs.stand': ");
  const CommandResult r = runLocoman("run " + m + " --out " + out);
  EXPECT_NE(r.output.find("config/controller/no-such-stand.yaml"), std::string::npos) << r.output;
  // A stand file that does not load is bad input too (named at its own line).
  const std::string bad_stand = write(dir + "/stand.yaml", readFile("config/controller/stand.yaml") + "extra: 1\n");
  expectBadInput("run config/missions/default.yaml --set configs.stand=" + bad_stand + " --out " + out,
                 bad_stand + ":" + std::to_string(lineOf(readFile(bad_stand), "extra:")) + ": key 'extra': unknown key");
}

TEST_F(Validation, MissionWalkSpeedHasTheWalkCommandsRange) {
  const std::string text = missionWithPhases("  - type: walk\n    velocity: [3.9, 0.0, 0.0]\n    duration_s: 1.0\n");
  const std::string m = write(dir + "/m.yaml", text);
  const std::string range = "[-1.5, 1.5] (start.max_speed_mps in config/controller/locomotion.yaml)";
  expectBadInput("run " + m + " --out " + out, m + ":" + std::to_string(lineOf(text, "velocity:")) +
                                                  ": key 'phases[0].velocity': vx 3.9 is outside " + range);
  expectBadInput("walk --vx 3.9 --seconds 0.5 --out " + out, "--vx 3.9 is outside " + range);
  // The yaw rate has its own limit, the same for both.
  const std::string yaw = missionWithPhases("  - type: walk\n    velocity: [0.0, 0.0, -2.5]\n    duration_s: 1.0\n");
  expectBadInput("run " + write(dir + "/y.yaml", yaw) + " --out " + out,
                 "yaw rate -2.5 is outside [-2, 2] (start.max_yaw_rate_radps in config/controller/locomotion.yaml)");
  expectBadInput("walk --yaw-rate -2.5 --seconds 0.5 --out " + out,
                 "--yaw-rate -2.5 is outside [-2, 2] (start.max_yaw_rate_radps in config/controller/locomotion.yaml)");
}

TEST_F(Validation, SetOfOnePathTwiceIsRejected) {
  expectBadInput("run config/missions/default.yaml --set phases.0.timeout_s=5 --set phases.0.timeout_s=6 --out " + out,
                 "locoman run: error: --set phases.0.timeout_s given twice ('--set phases.0.timeout_s=5' and "
                 "'--set phases.0.timeout_s=6'): give each path once");
  // The same list element written two ways is the same path.
  expectBadInput("run config/missions/default.yaml --set phases.0.timeout_s=5 --set phases.00.timeout_s=6 --out " + out,
                 "--set phases.00.timeout_s given twice");
  EXPECT_EQ(errorOf([] { parseConfigOverrides({"a.b=1", "a.c=2", "a.b=3"}); }),
            "--set a.b given twice ('--set a.b=1' and '--set a.b=3'): give each path once");
  EXPECT_EQ(errorOf([] { parseConfigOverrides({"a.b=1", "a.c=2", "b=3"}); }), "(no error)");
}

TEST_F(Validation, UnreachableStandHeightsAreRejected) {
  const std::string text = missionWithPhases("  - type: stand\n    height_m: 0.9\n");
  const std::string m = write(dir + "/m.yaml", text);
  expectBadInput("run " + m + " --out " + out,
                 m + ":" + std::to_string(lineOf(text, "height_m: 0.9")) +
                     ": key 'phases[0].height_m': 0.9 m is out of the legs' reach: the robot "
                     "(config/robot/aliengo.yaml) stands at ");
  // The stand command's own height (stand.yaml), named at its key.
  std::string stand = readFile("config/controller/stand.yaml");
  const std::string from = "height_m: 0.38";
  stand.replace(stand.find(from), from.size(), "height_m: 0.9");
  const std::string s = write(dir + "/stand.yaml", stand);
  expectBadInput("stand --seconds 0.1 --stand-config " + s + " --out " + out,
                 s + ":" + std::to_string(lineOf(stand, "height_m: 0.9")) +
                     ": key 'stand.height_m': 0.9 m is out of the legs' reach (the robot stands at ");
}

TEST_F(Validation, UnreachableWalkingHeightIsRejected) {
  std::string loco = readFile("config/controller/locomotion.yaml");
  const std::string from = "default_height_m: 0.38";
  loco.replace(loco.find(from), from.size(), "default_height_m: 0.58");
  const std::string l = write(dir + "/locomotion.yaml", loco);
  expectBadInput("walk --seconds 0.5 --locomotion " + l + " --out " + out,
                 l + ":" + std::to_string(lineOf(loco, "default_height_m: 0.58")) +
                     ": key 'start.default_height_m': 0.58 m is out of the legs' reach (the robot stands at ");
  // The same in a mission run (its locomotion file, through an override of configs).
  expectBadInput("run config/missions/default.yaml --set configs.locomotion=" + l + " --out " + out,
                 l + ":" + std::to_string(lineOf(loco, "default_height_m: 0.58")) +
                     ": key 'start.default_height_m': 0.58 m is out of the legs' reach");
}

TEST_F(Validation, StandGaitTakesNoVelocityCommand) {
  expectBadInput("walk --gait stand --vx 0.3 --seconds 0.5 --out " + out,
                 "locoman walk: error: --vx 0.3 is outside [0, 0] (the stand gait never steps: a velocity command "
                 "needs a walking gait (trot, walk, pace))");
  expectBadInput("walk --gait stand --yaw-rate 0.1 --seconds 0.5 --out " + out, "--yaw-rate 0.1 is outside [0, 0]");
}

TEST_F(Validation, ArmTrajectoryIsCheckedAgainstTheMotorModelBeforeTheBus) {
  const std::string head = "gains:\n  kp_nm_per_rad: 200\n  kd_nms_per_rad: 3\nzero_first: false\nsettle_s: 0\nhold_s: 0\n";
  // 12 rad in 1 ms: 1.875 * 12 / 0.001 = 22500 rad/s at mid-segment.
  const std::string fast = head + "waypoints:\n  - [0.0, 0.0]\n  - [0.001, 12.0]\n";
  const std::string f = write(dir + "/fast.yaml", fast);
  // The interface does not exist: the trajectory must be refused before the bus is opened.
  expectBadInput("arm --can nosuchcan0 --trajectory " + f + " --out " + out,
                 f + ":" + std::to_string(lineOf(fast, "- [0.0")) +  // (the list's line, as for every key)
                     ": key 'waypoints': the segment to line " + std::to_string(lineOf(fast, "[0.001")) +
                     " (12 rad in 0.001 s) needs 22500 rad/s, beyond the velocity range [-50, 50] rad/s of the "
                     "motor model AK10-9 (its MIT protocol range); give it more time");
  std::string stiff = head + "waypoints:\n  - [0.0, 0.0]\n  - [1.0, 0.5]\n";
  stiff.replace(stiff.find("200"), 3, "4000");
  const std::string k = write(dir + "/stiff.yaml", stiff);
  expectBadInput("arm --can nosuchcan0 --trajectory " + k + " --out " + out,
                 k + ":2: key 'gains.kp_nm_per_rad': 4000 is outside the kp range [0, 500] of the motor model "
                     "AK10-9 (its MIT protocol range)");
  const CommandResult r = runLocoman("arm --can nosuchcan0 --trajectory " + k + " --out " + out);
  EXPECT_EQ(r.output.find("nosuchcan0"), std::string::npos) << "the bus was opened first: " << r.output;
  // The same loader with a slower motor model: its velocity range.
  const MotorModel ak80 = loadMotorModel("config/arm/motors/ak80-9.yaml");
  const std::string medium = head + "waypoints:\n  - [0.0, 0.0]\n  - [0.1, 2.0]\n";  // 37.5 rad/s
  EXPECT_NE(errorOf([&] { loadArmTrajectoryFromString(medium, "m.yaml", ak80.actuator); })
                .find("needs 37.5 rad/s, beyond the velocity range [-25.64, 25.64] rad/s of the motor model AK80-9"),
            std::string::npos);
  const MotorModel ak10 = loadMotorModel("config/arm/motors/ak10-9.yaml");
  EXPECT_EQ(errorOf([&] { loadArmTrajectoryFromString(medium, "m.yaml", ak10.actuator); }), "(no error)");
  EXPECT_EQ(errorOf([&] { loadArmTrajectory("config/arm/trajectory.yaml", ak10.actuator); }), "(no error)");
}

}  // namespace
}  // namespace locoman
