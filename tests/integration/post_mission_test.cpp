// The whole run is judged (issue 20): after its last phase a mission's run
// holds for mission_controller.run.post_mission_hold_s, standing still with
// the payload compensated, and a fall-limit breach in that hold fails the run
// (exit 1, status and reason fell_after_mission) while every whole-run metric
// covers the hold's ticks too.
//
// The falling run: E1's baseline (3 kg lifted to a set arm angle, then a 2 s
// wait) finishes its last phase standing and pitches past the 0.6 rad abort
// limit about 0.7 s later (its MPC knows nothing of the held box).

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/program_runner.hpp"

namespace {

using locoman::test::CommandResult;
using locoman::test::freshTempDir;
using locoman::test::jsonNumber;
using locoman::test::jsonString;
using locoman::test::readFile;
using locoman::test::runLocoman;

const char* const kE1 = "config/missions/experiments/e1_lift_3kg.yaml";

/// The summary's "post_mission" object (its own keys shadow the whole-run metrics of the same name).
std::string postMission(const std::string& summary) {
  const std::size_t at = summary.find("\"post_mission\": {");
  if (at == std::string::npos) return "";
  return summary.substr(at, summary.find('}', at) - at + 1);
}

// After the hold the run waits for the arm driver's disable sequence: zero command and exit
// motor mode, answered in the next tick (2 ticks), repeated at most exit_attempts (3) times.
constexpr double kArmDisableTicksMax = 10.0;

TEST(PostMission, ARunThatFallsAfterItsLastPhaseFails) {
  const std::string out = freshTempDir("post_mission", "falls").string();
  const CommandResult r = runLocoman(std::string("run ") + kE1 + " --controller baseline --out " + out);
  ASSERT_EQ(r.exit_code, 1) << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_NE(s.find("\"success\": false"), std::string::npos) << s;
  EXPECT_EQ(jsonString(s, "status"), "fell_after_mission") << s;
  EXPECT_EQ(jsonString(s, "failure_reason"), "fell_after_mission") << s;
  // Every phase of the mission itself succeeded: it is the hold that failed.
  EXPECT_NE(r.output.find("mission_succeeded"), std::string::npos) << r.output;
  EXPECT_EQ(s.find("\"outcome\": \"failed\""), std::string::npos) << s;
  // The reason names the tick and time, how far into the hold, which limit and the measured value.
  const std::string reason = jsonString(s, "reason");
  const std::regex want(
      "fell_after_mission: at t=[0-9.]+ s \\(tick [0-9]+\\), [0-9.]+ s into the post-mission hold "
      "\\(mission_controller.run.post_mission_hold_s 3 s\\) after phase 3 'wait' \\(wait\\), the last, succeeded: "
      "fall_(pitch|roll|height): (\\|pitch\\||\\|roll\\||base height) [0-9.]+ (rad|m) (above|below) "
      "abort\\.(max_abs_pitch_rad|max_abs_roll_rad|min_base_height_m) [0-9.]+ (rad|m)");
  EXPECT_TRUE(std::regex_search(reason, want)) << reason;
  EXPECT_NE(r.output.find("FAILED (fell after the mission)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("reason: fell_after_mission"), std::string::npos) << r.output;
  const std::string pm = postMission(s);
  EXPECT_NE(pm.find("\"fell\": true"), std::string::npos) << pm;
  // The breach came after the mission's end, inside the hold.
  const double end_s = jsonNumber(s, "time_to_complete_s");
  EXPECT_TRUE(std::isnan(end_s)) << "a failed run has no completion time";
  EXPECT_GT(jsonNumber(pm, "fall_tick"), jsonNumber(pm, "start_tick")) << pm;
  EXPECT_GT(jsonNumber(pm, "max_pitch_error_rad"), 0.5) << pm;
}

TEST(PostMission, TheHoldIsWhatJudgesItAndTheMetricsCoverIt) {
  // The same run with no hold ends at the mission's end, before the fall: it "succeeds"
  // (what every run reported before the hold), and its errors are the mission's alone.
  const std::string none = freshTempDir("post_mission", "no_hold").string();
  const CommandResult a = runLocoman(std::string("run ") + kE1 +
                                     " --controller baseline --set mission_controller.run.post_mission_hold_s=0 --out " + none);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const std::string fell = freshTempDir("post_mission", "falls_metrics").string();
  const CommandResult b = runLocoman(std::string("run ") + kE1 + " --controller baseline --out " + fell);
  ASSERT_EQ(b.exit_code, 1) << b.output;
  const std::string sa = readFile(none + "/summary.json"), sb = readFile(fell + "/summary.json");
  // No hold: only the arm's disable sequence (zero command, exit motor mode, its reply) follows the mission.
  EXPECT_LE(jsonNumber(postMission(sa), "ticks"), kArmDisableTicksMax) << sa;
  // The whole-run metrics include the fall in the hold: far above the mission's own errors.
  EXPECT_LT(jsonNumber(sa, "max_pitch_error_rad"), 0.3) << sa;
  EXPECT_GT(jsonNumber(sb, "max_pitch_error_rad"), 0.5) << sb;
  EXPECT_GE(jsonNumber(sb, "max_pitch_error_rad"), jsonNumber(postMission(sb), "max_pitch_error_rad"));
  EXPECT_GT(jsonNumber(sb, "measured_ticks"), jsonNumber(sa, "measured_ticks") + 2999.0) << sb;
}

TEST(PostMission, ARunThatHoldsSucceedsWithMetricsOverTheHold) {
  const std::string out = freshTempDir("post_mission", "holds").string();
  const CommandResult r = runLocoman(std::string("run ") + kE1 + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_EQ(jsonString(s, "status"), "succeeded") << s;
  const std::string pm = postMission(s);
  // The full configured hold ran (3 s at 1 kHz), after the mission's end, and nothing fell.
  EXPECT_EQ(jsonNumber(pm, "configured_s"), 3.0) << pm;
  // The hold, then the arm's disable sequence (a few ticks, judged like the rest).
  EXPECT_GE(jsonNumber(pm, "ticks"), 3000.0) << pm;
  EXPECT_LE(jsonNumber(pm, "ticks"), 3000.0 + kArmDisableTicksMax) << pm;
  EXPECT_NE(pm.find("\"fell\": false"), std::string::npos) << pm;
  const double ticks = jsonNumber(s, "ticks");
  const double end_tick = std::round(jsonNumber(s, "time_to_complete_s") / 0.001);
  EXPECT_GE(ticks, end_tick + 3000.0) << s;
  EXPECT_LE(ticks, end_tick + 3000.0 + kArmDisableTicksMax) << s;
  // The whole-run errors cover the hold: measured on its ticks and at least its own maxima.
  EXPECT_GE(jsonNumber(s, "measured_ticks"), 3000.0) << s;
  EXPECT_GE(jsonNumber(s, "max_pitch_error_rad"), jsonNumber(pm, "max_pitch_error_rad")) << s;
  EXPECT_GE(jsonNumber(s, "max_com_height_error_m"), jsonNumber(pm, "max_height_error_m")) << s;
  EXPECT_FALSE(std::isnan(jsonNumber(pm, "max_pitch_error_rad"))) << pm;  // measured in the hold, not null
}

// The hold compensates the payload as the last phase did: a mission whose last
// phase lifts the box holds it where the lift put it, exactly as E1 does in its
// wait after the same lift (the timeseries agree to the last digit up to the
// lift-last run's end, the phase column apart), and the baseline falls there
// at the very tick it falls in E1.
TEST(PostMission, AHoldAfterALiftCarriesTheBoxAsAWaitWould) {
  const std::string last = freshTempDir("post_mission", "lift_last").string();
  const std::string wait = freshTempDir("post_mission", "lift_wait").string();
  const CommandResult a = runLocoman("run tests/data/missions/lift_last_phase.yaml --out " + last);
  const CommandResult b = runLocoman(std::string("run ") + kE1 + " --out " + wait);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  // Every column but the phase (column 20), row by row, over the lift-last run's rows.
  auto rows = [](const std::string& csv) {
    std::vector<std::string> out;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);) {
      std::string cut;
      std::istringstream cells(line);
      int col = 0;
      for (std::string cell; std::getline(cells, cell, ',');)
        if (++col != 20) cut += cell + ",";
      out.push_back(cut);
    }
    return out;
  };
  const std::vector<std::string> ra = rows(readFile(last + "/timeseries.csv"));
  const std::vector<std::string> rb = rows(readFile(wait + "/timeseries.csv"));
  ASSERT_GT(ra.size(), 500u);
  ASSERT_GT(rb.size(), ra.size());
  // The rows of the mission and its hold (after the hold the lift-last run disables its arm).
  const std::string sa = readFile(last + "/summary.json");
  const double hold_end_s = jsonNumber(sa, "time_to_complete_s") + jsonNumber(postMission(sa), "configured_s");
  std::size_t compared = 0;
  for (std::size_t i = 1; i < ra.size() && std::stod(ra[i].substr(0, ra[i].find(','))) < hold_end_s - 1e-9; ++i) {
    ASSERT_EQ(ra[i], rb[i]) << "row " << i;
    ++compared;
  }
  EXPECT_GT(compared, 500u);
  const CommandResult c =
      runLocoman("run tests/data/missions/lift_last_phase.yaml --controller baseline --out " + last + "_baseline");
  const CommandResult d = runLocoman(std::string("run ") + kE1 + " --controller baseline --out " + wait + "_baseline");
  ASSERT_EQ(c.exit_code, 1) << c.output;
  ASSERT_EQ(d.exit_code, 1) << d.output;
  const double fall_c = jsonNumber(postMission(readFile(last + "_baseline/summary.json")), "fall_tick");
  EXPECT_EQ(fall_c, jsonNumber(postMission(readFile(wait + "_baseline/summary.json")), "fall_tick"));
  EXPECT_FALSE(std::isnan(fall_c));
}

TEST(PostMission, TheHoldIsValidatedLikeEveryKey) {
  const std::string out = freshTempDir("post_mission", "bad").string();
  const CommandResult r =
      runLocoman(std::string("run ") + kE1 + " --set mission_controller.run.post_mission_hold_s=-1 --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("config/controller/mission_controller.yaml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("post_mission_hold_s"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("mission_started"), std::string::npos) << r.output;
  // In the file: its path, line and key.
  const std::string dir = freshTempDir("post_mission", "bad_file").string();
  std::string text = readFile("config/controller/mission_controller.yaml");
  const std::string key = "post_mission_hold_s: 3.0";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "post_mission_hold_s: 100");
  std::ofstream(dir + "/mission_controller.yaml") << text;
  const CommandResult f = runLocoman(std::string("run ") + kE1 + " --mission-controller " + dir +
                                     "/mission_controller.yaml --out " + out);
  EXPECT_EQ(f.exit_code, 2) << f.output;
  EXPECT_TRUE(std::regex_search(f.output, std::regex("mission_controller\\.yaml:[0-9]+: key 'run\\.post_mission_hold_s': "
                                                     "value 100 out of range \\[0, 60\\]")))
      << f.output;
}

}  // namespace
