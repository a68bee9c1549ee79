// The viewer page shows why a run failed (issue 22, item 6), checked in
// headless Chromium: the reason and the failing phase in the header and in a
// banner that is never clipped, a failure marker on every plot, the abort
// limit drawn, and the manipulation force the planner published beside the
// one the MPC was given (read from the run log by `view`), plus series the
// user chooses with --series.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "support/program_runner.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::runCommand;
using test::runLocoman;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

bool haveChromium() { return runCommand("command -v chromium >/dev/null 2>&1").exit_code == 0; }

/// The page's status line (LOCOMAN_STATUS {...}, viewer.js report()) after loading at #t=...
std::string pageStatus(const fs::path& page, const std::string& hash) {
  const fs::path profile = test::freshTempDir("locoman_debugger_viewer", "chromium_profile");
  const CommandResult r = runCommand(
      "chromium --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync --disable-dev-shm-usage "
      "--hide-scrollbars --virtual-time-budget=3000 --window-size=1400,900 --user-data-dir=" + profile.string() +
      " --dump-dom 'file://" + page.string() + "#" + hash + "' 2>/dev/null");
  const std::size_t at = r.output.find("<pre id=\"status\">LOCOMAN_STATUS ");
  if (at == std::string::npos) return {};
  return r.output.substr(at, r.output.find("</pre>", at) - at);
}

TEST(DebuggerViewer, AFailedRunsPageShowsTheReasonTheMarkerTheLimitAndThePlannedForce) {
  if (!haveChromium()) GTEST_SKIP() << "chromium is not installed (make deps)";
  const fs::path d = test::freshTempDir("locoman_debugger_viewer", "baseline_8kg");
  const CommandResult run = runLocoman("run config/missions/experiments/e2_lift_carry.yaml --controller baseline --set "
                                       "world.boxes.0.mass_kg=8 --out " + (d / "out").string());
  ASSERT_EQ(run.exit_code, 1) << run.output;
  const CommandResult v = runLocoman("view " + (d / "out").string() + " --series base.pitch,mpc.status --out " +
                                     (d / "page.html").string());
  ASSERT_EQ(v.exit_code, 0) << v.output;
  const std::string st = pageStatus(d / "page.html", "t=2.5");
  ASSERT_FALSE(st.empty()) << "no status line";
  EXPECT_TRUE(contains(st, "\"ready\":true")) << st;
  EXPECT_TRUE(contains(st, "\"errors\":[],\"blocked\":[]")) << st;
  EXPECT_TRUE(contains(st, "\"headline\":\"e2_lift_carry · FAILED: fall_pitch in phase 3 carry at t = 2.777 s\""))
      << st;
  EXPECT_TRUE(contains(st, "\"failure_banner\":\"FAILED: phase 3 &#39;carry&#39; (carry) failed at t=2.777 s: "
                           "fall_pitch: |pitch| 0.605 rad above abort.max_abs_pitch_rad 0.6 rad\"") ||
              contains(st, "\"failure_banner\":\"FAILED: phase 3 'carry' (carry) failed at t=2.777 s: fall_pitch: "
                           "|pitch| 0.605 rad above abort.max_abs_pitch_rad 0.6 rad\""))
      << st;
  // A marker on every plot (8: the 7 of a mission page and the one of --series), the pitch limit at +-0.6.
  EXPECT_TRUE(contains(st, "\"plots\":8,\"plots_drawn\":8,")) << st;
  EXPECT_TRUE(contains(st, "\"failure_markers\":8,\"limit_lines\":2,")) << st;
  EXPECT_TRUE(contains(st, "\"log_series\":[\"state.pipeline.published.force_on_robot_n[0].xyz[0]\","
                           "\"state.pipeline.published.force_on_robot_n[0].xyz[1]\","
                           "\"state.pipeline.published.force_on_robot_n[0].xyz[2]\",\"truth.base.rpy_rad[1]\","
                           "\"out.diag.mpc.last_status\"]"))
      << st;
  const CommandResult bad = runLocoman("view " + (d / "out").string() + " --series base.pich --out " +
                                       (d / "bad.html").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_TRUE(contains(bad.output, "--series: no field 'base.pich'")) << bad.output;
  EXPECT_FALSE(fs::exists(d / "bad.html"));
}

TEST(DebuggerViewer, ASuccessfulRunsPageHasNoFailureMarker) {
  if (!haveChromium()) GTEST_SKIP() << "chromium is not installed (make deps)";
  const fs::path d = test::freshTempDir("locoman_debugger_viewer", "stand");
  ASSERT_EQ(runLocoman("stand --seconds 3 --out " + (d / "out").string()).exit_code, 0);
  ASSERT_EQ(runLocoman("view " + (d / "out").string()).exit_code, 0);
  const std::string st = pageStatus(d / "out" / "view.html", "t=1");
  ASSERT_FALSE(st.empty());
  EXPECT_TRUE(contains(st, "\"ready\":true")) << st;
  EXPECT_TRUE(contains(st, "\"failure_markers\":0,\"limit_lines\":0,")) << st;
  EXPECT_TRUE(contains(st, "\"failure_banner\":null")) << st;
  EXPECT_TRUE(contains(st, "\"log_series\":[]")) << st;
}

}  // namespace
}  // namespace locoman
