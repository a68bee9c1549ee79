// What the outputs say (issue 18, items 6, 7, 10, 15): every file is valid
// JSON whatever a name holds, the page embeds its data safely, a run's
// summary says how and why it ended with the measured values, `view` checks
// its inputs, and the view data ends at the run's final state. Each test runs
// this build's locoman as a subprocess and checks the exit code and the text.

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <fstream>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "locoman/core/json_check.hpp"
#include "locoman/core/json_writer.hpp"
#include "support/program_runner.hpp"

namespace {

using locoman::test::CommandResult;
using locoman::test::freshTempDir;
using locoman::test::readFile;
using locoman::test::runCommand;
using locoman::test::runLocoman;

bool exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
}

// `expr` evaluated by Python on the parsed JSON file `path` (as d), printed
// with json.dumps (so strings come back escaped, in ASCII). Exit 0 only if
// the file parses.
std::string shellQuoted(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

CommandResult pyJson(const std::string& path, const std::string& expr) {
  const std::string script = "import json,sys; d=json.load(open(sys.argv[1], encoding='utf-8')); print(json.dumps(" + expr + "))";
  return runCommand("python3 -c " + shellQuoted(script) + " " + shellQuoted(path));
}

// The same with several files, parsed into the list d (one Python start: it is slow on a loaded machine).
CommandResult pyJsonFiles(const std::vector<std::string>& paths, const std::string& expr) {
  const std::string script = "import json,sys; d=[json.load(open(p, encoding='utf-8')) for p in sys.argv[1:]]; "
                             "print(json.dumps(" + expr + "))";
  std::string cmd = "python3 -c " + shellQuoted(script);
  for (const std::string& p : paths) cmd += " " + shellQuoted(p);
  return runCommand(cmd);
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// The default mission with its first lines replaced (`from` -> `to`, each once), written into `dir`.
std::string missionVariant(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = readFile("config/missions/default.yaml");
  for (const auto& [from, to] : edits) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  }
  const std::string path = dir + "/mission.yaml";
  writeFile(path, text);
  return path;
}

// The text of the page's <script type="application/json" id=ID> element.
std::string embedded(const std::string& page, const std::string& id) {
  const std::string open = "<script type=\"application/json\" id=\"" + id + "\">";
  const std::size_t a = page.find(open);
  if (a == std::string::npos) return "";
  const std::size_t b = page.find("</script>", a + open.size());
  return b == std::string::npos ? "" : page.substr(a + open.size(), b - a - open.size());
}

// --- item 6: one JSON string writer; the page embeds its data safely

TEST(CliReports, TheJsonStringWriterEscapesEveryControlCharacterAndKeepsUtf8) {
  using locoman::jsonString;
  EXPECT_EQ(jsonString("a\"b\\c/d"), "\"a\\\"b\\\\c/d\"");
  EXPECT_EQ(jsonString("\n\r\t\b\f"), "\"\\n\\r\\t\\b\\f\"");
  for (int c = 0; c < 0x20; ++c) {
    const std::string s = jsonString(std::string(1, static_cast<char>(c)));
    EXPECT_TRUE(s.size() == 4 || s.size() == 8) << c << " " << s;  // "\n" or "\u00XX"
    EXPECT_EQ(locoman::jsonSyntaxError(s), "") << c << " " << s;
  }
  EXPECT_EQ(jsonString(std::string("\x01\x1f\x7f", 3)), "\"\\u0001\\u001f\\u007f\"");
  EXPECT_EQ(jsonString("caf\xc3\xa9 \xe6\x97\xa5 \xf0\x9f\xa4\x96"), "\"caf\xc3\xa9 \xe6\x97\xa5 \xf0\x9f\xa4\x96\"");  // UTF-8 as is
  EXPECT_EQ(jsonString("a\xff\xc3"), "\"a\\ufffd\\ufffd\"");  // not UTF-8: the replacement character
  EXPECT_EQ(jsonString("\xe2\x80\xa8"), "\"\\u2028\"");        // a line break to JavaScript
  EXPECT_EQ(locoman::jsonForHtmlScript("{\"n\": \"</script><!--&\"}"),
            "{\"n\": \"\\u003c/script\\u003e\\u003c!--\\u0026\"}");
  EXPECT_EQ(locoman::jsonNumber(NAN), "null");
  EXPECT_EQ(locoman::jsonSyntaxError("{\"a\": [1, 2,]}"), "line 1, column 13: unexpected character ']' where a value must start");
  EXPECT_EQ(locoman::jsonSyntaxError("{\"a\": \"x\ny\"}"), "line 1, column 9: raw control character in a string (must be escaped)");
  EXPECT_EQ(locoman::jsonSyntaxError(std::string(100, '[')), "line 1, column 66: nesting deeper than 64 levels");
}

TEST(CliReports, NamesWithQuotesBackslashesControlCharactersAndScriptTagsGiveValidFiles) {
  const std::string dir = freshTempDir("cli_reports", "json_names").string();
  const std::string out = dir + "/out";
  // YAML double-quoted escapes: a quote, a backslash, a newline, U+0001, then HTML that would end a <script>.
  const std::string mission = missionVariant(
      dir, {{"name: default", "name: \"a\\\"b\\\\c\\nd\\x01 </script><!--<script>\""},
            {"  - type: stand\n    height_m: 0.38", "  - type: stand\n    name: \"st\\\"and</SCRIPT>\"\n    height_m: 0.38"}});
  const CommandResult r = runLocoman("run " + mission + " --max-seconds 0.3 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;  // cut by --max-seconds: not a success
  const std::string expected_name = "\"a\\\"b\\\\c\\nd\\u0001 </script><!--<script>\"";
  const std::string expected_phase = "\"st\\\"and</SCRIPT>\"";

  // The same through --set (a YAML value on the command line).
  const std::string out2 = dir + "/out2";
  const CommandResult s =
      runLocoman("run config/missions/default.yaml --set 'name=\"x\\\"y\\\\z\"' --max-seconds 0.2 --out " + out2);
  EXPECT_EQ(s.exit_code, 1) << s.output;

  // The page: the data cannot end its <script> or open a comment, and still parses to the same names.
  const CommandResult v = runLocoman("view " + out + " --out " + dir + "/page.html");
  ASSERT_EQ(v.exit_code, 0) << v.output;
  const std::string page = readFile(dir + "/page.html");
  for (const char* id : {"view-data", "summary-data"}) {
    const std::string data = embedded(page, id);
    ASSERT_FALSE(data.empty()) << id;
    EXPECT_EQ(data.find('<'), std::string::npos) << id;  // no "</script", "<!--", "<script" from the data
    EXPECT_EQ(data.find('>'), std::string::npos) << id;
    writeFile(dir + "/" + id + ".json", data);
  }

  // Every file parses (Python's json) and holds the names as they were given.
  const CommandResult j = pyJsonFiles(
      {out + "/summary.json", out + "/view.json", out2 + "/summary.json", dir + "/summary-data.json",
       dir + "/view-data.json"},
      "[d[0]['mission'], d[0]['scenario'], d[0]['notes']['mission'], d[0]['phases'][0]['name'], d[1]['scenario'], "
      "d[1]['phase_names'][0], d[2]['mission'], d[3]['mission'], d[4]['phase_names'][0]]");
  EXPECT_EQ(j.exit_code, 0) << j.output << readFile(out + "/summary.json") << readFile(out2 + "/summary.json");
  EXPECT_EQ(trimmed(j.output), "[" + expected_name + ", " + expected_name + ", " + expected_name + ", " +
                                   expected_phase + ", " + expected_name + ", " + expected_phase +
                                   ", \"x\\\"y\\\\z\", " + expected_name + ", " + expected_phase + "]");
  // The mission name appears in the page only escaped.
  EXPECT_EQ(page.find("<!--<script>"), std::string::npos);
}

// The page of such a run opens in a browser: its status line says ready, with no script error (needs chromium,
// as tests/integration/viewer_test.py; a few seconds of headless browser).
TEST(CliReports, ThePageOfARunWithSuchNamesLoadsInABrowser) {
  if (!exists("/usr/bin/chromium")) GTEST_SKIP() << "chromium not installed: the page was not opened";
  const std::string dir = freshTempDir("cli_reports", "json_names_page").string();
  const std::string mission = missionVariant(
      dir, {{"name: default", "name: \"a\\\"b\\\\c\\nd\\x01 </script><!--<script>\""},
            {"  - type: stand\n    height_m: 0.38", "  - type: stand\n    name: \"st\\\"and</SCRIPT>\"\n    height_m: 0.38"}});
  ASSERT_EQ(runLocoman("run " + mission + " --max-seconds 0.3 --out " + dir + "/out").exit_code, 1);
  const CommandResult v = runLocoman("view " + dir + "/out --out " + dir + "/page.html");
  ASSERT_EQ(v.exit_code, 0) << v.output;
  const std::string profile = freshTempDir("cli_reports", "chromium_profile").string();
  const CommandResult b = runCommand("timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu "
                                     "--enable-unsafe-swiftshader --disable-dev-shm-usage --no-first-run --disable-quic "
                                     "--disable-background-networking --disable-component-update --disable-sync "
                                     "--virtual-time-budget=3000 --user-data-dir=" + profile +
                                     " --dump-dom 'file://" + dir + "/page.html#t=0.1' 2>/dev/null");
  const std::size_t at = b.output.find("LOCOMAN_STATUS {");
  ASSERT_NE(at, std::string::npos) << b.output.substr(0, 2000);
  const std::string status = b.output.substr(at, b.output.find("</pre>", at) - at);
  EXPECT_NE(status.find("\"ready\":true"), std::string::npos) << status;
  EXPECT_NE(status.find("\"errors\":[]"), std::string::npos) << status;
  EXPECT_NE(status.find("\"phase\":\"st\\\"and&lt;/SCRIPT&gt;\""), std::string::npos) << status;
}

// --- item 7: outputs that say how and why the run ended

TEST(CliReports, WalkStoppedBySignalSaysStoppedNotFell) {
  const std::string out = freshTempDir("cli_reports", "walk_signal").string() + "/out";
  // SIGINT once the run is under way (its run log exists), well before --seconds.
  const CommandResult r = runCommand(
      "( " + std::string(LOCOMAN_BINARY) + " walk --seconds 30 --out " + out + " & pid=$!; " +
      "for i in $(seq 600); do [ -e " + out + "/.run.lmlog.partial ] && break; sleep 0.05; done; sleep 0.5; "
      "kill -INT $pid; wait $pid )");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("walk: STOPPED (stopped by signal SIGINT at t="), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("fell"), std::string::npos) << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_NE(s.find("\"ok\": false"), std::string::npos) << s;
  EXPECT_NE(s.find("\"status\": \"stopped\""), std::string::npos) << s;
  EXPECT_TRUE(std::regex_search(s, std::regex("\"reason\": \"stopped by signal SIGINT at t=[0-9.]+ s \\(after [0-9]+ of "
                                               "30000 ticks\\)\"")))
      << s;
}

TEST(CliReports, WalkThatFallsSaysWhenWhichLimitAndTheMeasuredValue) {
  const std::string out = freshTempDir("cli_reports", "walk_fell").string() + "/out";
  // A 2000 N sideways push for 0.3 s knocks the standing robot over.
  const CommandResult r = runLocoman("walk --seconds 6 --push-n 2000 --push-at-s 3 --push-duration-s 0.3 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const std::regex why("robot fell at t=3\\.[0-9]{3} s: \\|roll\\| 1\\.[0-9]{3} rad above the fall limit 1\\.000 rad");
  EXPECT_TRUE(std::regex_search(r.output, std::regex("^walk: FAILED \\(robot fell at t="))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, why)) << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_NE(s.find("\"status\": \"failed\""), std::string::npos) << s;
  EXPECT_TRUE(std::regex_search(s, std::regex("\"reason\": \"robot fell at t=3\\.[0-9]{3} s: \\|roll\\| 1\\.[0-9]{3} rad "
                                              "above the fall limit 1\\.000 rad\""))) << s;
}

TEST(CliReports, RunCutByMaxSecondsHasItsOwnStatusAndNullForWhatWasNeverMeasured) {
  const std::string out = freshTempDir("cli_reports", "max_seconds").string() + "/out";
  const CommandResult r = runLocoman("run config/missions/default.yaml --max-seconds 0.5 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("mission default: STOPPED at --max-seconds after 0.50 s, object never grasped"),
            std::string::npos)
      << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_NE(s.find("\"status\": \"max_seconds_reached\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"reason\": \"max_seconds_reached: the --max-seconds limit of 0.5 s was reached while "),
            std::string::npos)
      << s;
  EXPECT_EQ(s.find("\"running\""), std::string::npos) << s;
  // Still standing up: no reference was tracked, the box never grasped, no phase measured.
  for (const char* key : {"max_com_height_error_m", "max_pitch_error_rad", "max_abs_pitch_ref_rad",
                          "object_max_rise_m", "object_carry_distance_m", "time_to_complete_s"})
    EXPECT_NE(s.find("\"" + std::string(key) + "\": null"), std::string::npos) << key << "\n" << s;
  const CommandResult j = pyJson(out + "/summary.json", "[p['metrics']['max_height_error_m'] for p in d['phases']]");
  EXPECT_EQ(j.exit_code, 0) << j.output;
  EXPECT_EQ(trimmed(j.output), "[null, null, null, null, null, null, null, null]") << j.output;
}

TEST(CliReports, FailedMissionSaysWhichPhaseWhichLimitAndTheMeasuredValue) {
  const std::string out = freshTempDir("cli_reports", "fail_reason").string() + "/out";
  // A pitch limit the standing robot cannot keep.
  const CommandResult r =
      runLocoman("run config/missions/default.yaml --set phases.0.abort.max_abs_pitch_rad=0.000001 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const std::regex why("phase 0 'stand' \\(stand\\) failed at t=[0-9.]+ s: fall_pitch: \\|pitch\\| [0-9.]+ rad above "
                       "abort.max_abs_pitch_rad 1e-06 rad");
  EXPECT_TRUE(std::regex_search(r.output, why)) << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_NE(s.find("\"status\": \"failed\""), std::string::npos) << s;
  EXPECT_TRUE(std::regex_search(s, std::regex("\"reason\": \"phase 0 'stand' \\(stand\\) failed at t=[0-9.]+ s: fall_pitch: "
                                              "\\|pitch\\| [0-9.]+ rad above abort.max_abs_pitch_rad 1e-06 rad\"")))
      << s;
}

TEST(CliReports, ObjectRiseIsMeasuredFromItsHeightAtTheGraspNotItsSpawnHeight) {
  const std::string dir = freshTempDir("cli_reports", "rise").string();
  // The box spawns 5 m up and falls onto the ground long before the robot reaches it.
  const std::string mission =
      missionVariant(dir, {{"position_m: [1.5, 0.0, 0.125]", "position_m: [1.5, 0.0, 5.0]"}});
  // Up to the end of the lift (5.4 .. 6.3 s).
  const CommandResult r = runLocoman("run " + mission + " --max-seconds 7 --out " + dir + "/out");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const std::string s = readFile(dir + "/out/summary.json");
  const double rise = locoman::test::jsonNumber(s, "object_max_rise_m");
  // The lift is 0.25 m; from the spawn height it would be 0.
  EXPECT_GT(rise, 0.15) << r.output << s;
  EXPECT_LT(rise, 0.40) << s;
  const std::regex line("object lifted (0\\.[0-9]+) m \\(above its height at the grasp\\)");
  EXPECT_TRUE(std::regex_search(r.output, line)) << r.output;
}

// --- item 10: view checks its inputs

class ViewInputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    run_ = freshTempDir("cli_reports", "view_run").string();
    const CommandResult r = runLocoman("stand --seconds 0.5 --out " + run_);
    ASSERT_EQ(r.exit_code, 1) << r.output;  // too short to hold: a complete run folder all the same
  }
  // A copy of the run folder with `file` replaced by `text`.
  std::string variant(const std::string& name, const std::string& file, const std::string& text) {
    const std::string d = freshTempDir("cli_reports", "view_" + name).string();
    for (const char* f : {"view.json", "summary.json"}) writeFile(d + "/" + f, readFile(run_ + "/" + f));
    writeFile(d + "/" + file, text);
    return d;
  }
  void expectRejected(const std::string& d, const std::string& message) {
    const CommandResult r = runLocoman("view " + d);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output, "locoman view: error: " + message + "\n");
    EXPECT_FALSE(exists(d + "/view.html")) << "a page was written for a bad input";
  }
  static std::string run_;
};
std::string ViewInputs::run_;

TEST_F(ViewInputs, TruncatedGarbageOrInconsistentFilesAreBadInputAndWriteNoPage) {
  const std::string view = readFile(run_ + "/view.json");
  const std::string summary = readFile(run_ + "/summary.json");
  ASSERT_GT(view.size(), 1000u);
  std::string d = variant("cut", "view.json", view.substr(0, view.size() / 2));
  {
    const CommandResult r = runLocoman("view " + d);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output.rfind("locoman view: error: " + d + "/view.json is not valid JSON (truncated or damaged?): line ", 0),
              0u)
        << r.output;
    EXPECT_FALSE(exists(d + "/view.html"));
  }
  d = variant("garbage", "view.json", "{\"format\":\"locoman-view\",\"version\":1,\n\"scenario\": stand}");
  expectRejected(d, d + "/view.json is not valid JSON (truncated or damaged?): line 2, column 13: unexpected "
                        "character 's' where a value must start; run the simulation again to rewrite it");
  // Valid JSON, but the columns do not match the sample count.
  std::string bad = view;
  const std::size_t at = bad.find("\"samples\":");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, std::string("\"samples\":").size(), "\"samples\":7,\"was\":");
  d = variant("samples", "view.json", bad);
  {
    const CommandResult r = runLocoman("view " + d);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_TRUE(std::regex_search(r.output, std::regex("error: " + d + "/view.json: series column \"[a-z_]+\" has [0-9]+ "
                                                       "values, not a multiple of the 7 samples\n")))
        << r.output;
    EXPECT_FALSE(exists(d + "/view.html"));
  }
  d = variant("summary_cut", "summary.json", summary.substr(0, summary.size() - 5));
  {
    const CommandResult r = runLocoman("view " + d);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_TRUE(std::regex_search(r.output, std::regex("error: " + d + "/summary.json is not valid JSON \\(truncated or "
                                                       "damaged\\?\\): line [0-9]+, column [0-9]+: unexpected end of the "
                                                       "text inside an object \\(truncated\\?\\)")))
        << r.output;
    EXPECT_FALSE(exists(d + "/view.html"));
  }
  d = variant("summary_array", "summary.json", "[1, 2]\n");
  expectRejected(d, d + "/summary.json: expected a JSON object, found array");
  d = variant("summary_not_run", "summary.json", "{\"name\": \"x\"}\n");
  expectRejected(d, d + "/summary.json: no boolean member \"ok\" (not a run summary)");
  // The untouched folder still gives a page.
  d = variant("good", "summary.json", summary);
  const CommandResult ok = runLocoman("view " + d);
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(exists(d + "/view.html"));
}

// --- item 15: the view data ends at the final state; knot arrays are visited up to their count

TEST_F(ViewInputs, ViewDataEndsAtTheRunsLastCycle) {
  // stand --seconds 0.5: 500 ticks, 0..499, sampled every 20 ticks: 480 is the last periodic sample.
  const CommandResult j = pyJson(run_ + "/view.json", "[d['series']['tick'][-2:], d['series']['t_s'][-1], "
                                                      "len(d['series']['tick']) == d['samples']]");
  EXPECT_EQ(j.exit_code, 0) << j.output;
  EXPECT_EQ(trimmed(j.output), "[[480, 499], 0.499, true]") << j.output;
  EXPECT_NE(readFile(run_ + "/summary.json").find("\"ticks\": 500,"), std::string::npos);
}

TEST(CliReports, PosePlanKnotsAreVisitedUpToTheirCount) {
  const std::string out = freshTempDir("cli_reports", "knots").string() + "/out";
  // Up to the lift, where the pose optimisation publishes plans of the MPC horizon (10 knots).
  const CommandResult r = runLocoman("run config/missions/default.yaml --max-seconds 7 --out " + out);
  ASSERT_TRUE(exists(out + "/run.lmlog")) << r.output;
  const CommandResult p = runLocoman("replay " + out + "/run.lmlog --exec 'break phase lift;continue;step 200;"
                                     "print state.pipeline.published.pose.num_knots;"
                                     "print state.pipeline.published.pose.knot[9].arm_q_rad;"
                                     "print state.pipeline.published.pose.knot[10].arm_q_rad'");
  EXPECT_NE(p.output.find("state.pipeline.published.pose.num_knots = 10\n"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find("state.pipeline.published.pose.knot[9].arm_q_rad = "), std::string::npos) << p.output;
  EXPECT_NE(p.output.find("no field 'state.pipeline.published.pose.knot[10].arm_q_rad'"), std::string::npos)
      << p.output;
}

}  // namespace
