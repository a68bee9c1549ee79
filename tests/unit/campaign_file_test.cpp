// Campaign files (docs/campaigns.md): validation with file:line:key errors,
// expansion into runs (grid order, random draws, seeds deterministic and
// shared by the controllers of a point), jobs.txt, and the results helpers
// (summary read back, Wilson interval, results.csv columns).

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <string>

#include "locoman/campaign/campaign.hpp"
#include "locoman/campaign/campaign_results.hpp"
#include "locoman/core/error.hpp"
#include "support/program_runner.hpp"

namespace {

using namespace locoman::campaign;

std::string writeCampaign(const std::string& name, const std::string& text) {
  const auto dir = locoman::test::freshTempDir("campaign_file_test", name);
  const std::string path = (dir / "c.yaml").string();
  std::ofstream(path) << text;
  return path;
}

const char* kHead =
    "name: t\n"
    "mission: tests/data/campaigns/stand_short.yaml\n"
    "controllers: [locomanip, baseline]\n";

std::string loadError(const std::string& name, const std::string& text) {
  try {
    loadCampaign(writeCampaign(name, text));
  } catch (const locoman::Error& e) {
    return e.what();
  }
  return "";
}

TEST(CampaignFile, ErrorsNameFileLineAndKey) {
  EXPECT_NE(loadError("unknown", std::string(kHead) + "sampels: 3\n").find("c.yaml:4: key 'sampels': unknown key"),
            std::string::npos);
  EXPECT_NE(loadError("controller", "name: t\nmission: m.yaml\ncontrollers: [locomanip, mpc2]\n")
                .find("c.yaml:3: key 'controllers': 'mpc2' is not one of"),
            std::string::npos);
  EXPECT_NE(loadError("twice", "name: t\nmission: m.yaml\ncontrollers: [baseline, baseline]\n").find("given twice"),
            std::string::npos);
  const std::string two = loadError("two_kinds", std::string(kHead) + "axes:\n  - path: a.b\n    values: [1]\n    uniform: [0, 1]\n");
  EXPECT_NE(two.find("c.yaml:5: key 'axes[0]': expected exactly one of"), std::string::npos) << two;
  const std::string step = loadError("step", std::string(kHead) + "axes:\n  - path: a.b\n    range: [0, 1]\n    step: 0\n");
  EXPECT_NE(step.find("c.yaml:7: key 'axes[0].step'"), std::string::npos) << step;
  const std::string seed = loadError("seed", std::string(kHead) + "axes:\n  - path: a.b\n    uniform: [0, 1]\nsamples: 3\n");
  EXPECT_NE(seed.find("key 'seed': missing required key"), std::string::npos) << seed;
  const std::string samples = loadError("samples", std::string(kHead) + "axes:\n  - path: a.b\n    uniform: [0, 1]\nseed: {base: 1}\n");
  EXPECT_NE(samples.find("key 'samples': missing required key"), std::string::npos) << samples;
  const std::string dup = loadError("dup", std::string(kHead) + "set: [a.b=1]\naxes:\n  - path: a.b\n    values: [1]\n");
  EXPECT_NE(dup.find("c.yaml:6: key 'axes[0].path': 'a.b' is already set"), std::string::npos) << dup;
  const std::string badpath = loadError("badpath", std::string(kHead) + "axes:\n  - path: a..b\n    values: [1]\n");
  EXPECT_NE(badpath.find("key 'axes[0].path': not a --set path"), std::string::npos) << badpath;
  const std::string own = loadError("own", std::string(kHead) + "run_options: [--out, x]\n");
  EXPECT_NE(own.find("key 'run_options': --out is set by the campaign itself"), std::string::npos) << own;
  EXPECT_NE(loadError("missing", "name: t\ncontrollers: [baseline]\n").find("key 'mission': missing required key"),
            std::string::npos);
}

TEST(CampaignFile, GridExpandsFirstAxisSlowestControllerFastest) {
  const Campaign c = loadCampaign(writeCampaign(
      "grid", std::string(kHead) + "set: [x.y=2]\naxes:\n  - path: a.b\n    values: [1, two]\n  - path: c.d\n"
                                   "    range: [0.5, 1.0]\n    step: 0.25\nseed: {base: 3, paths: [s.seed]}\n"));
  const auto runs = expandCampaign(c, "/bin/locoman", "out/c");
  ASSERT_EQ(runs.size(), 2u * 3u * 2u);
  EXPECT_EQ(runs[0].id, "r00000");
  EXPECT_EQ(runs[0].controller, "locomanip");
  EXPECT_EQ(runs[1].controller, "baseline");
  EXPECT_EQ(runs[0].axis_values, (std::vector<std::string>{"1", "0.5"}));
  EXPECT_EQ(runs[2].axis_values, (std::vector<std::string>{"1", "0.75"}));
  EXPECT_EQ(runs[4].axis_values, (std::vector<std::string>{"1", "1"}));
  EXPECT_EQ(runs[6].axis_values, (std::vector<std::string>{"two", "0.5"}));
  // The controllers of a point: the same values and seed (paired runs); points: different seeds.
  EXPECT_EQ(runs[0].seed, runs[1].seed);
  EXPECT_NE(runs[0].seed, runs[2].seed);
  EXPECT_EQ(runs[3].point, 1u);
  EXPECT_EQ(commandLine(runs[2].argv),
            "/bin/locoman run tests/data/campaigns/stand_short.yaml --controller locomanip --set x.y=2 --set a.b=1 "
            "--set c.d=0.75 --set s.seed=" + std::to_string(runs[2].seed) + " --out out/c/runs/r00002");
  const std::string jobs = jobsText(runs);
  EXPECT_EQ(std::count(jobs.begin(), jobs.end(), '\n'), 12);
  EXPECT_EQ(jobs.substr(0, jobs.find('\n')), commandLine(runs[0].argv));
}

TEST(CampaignFile, RandomDrawsAreSeededAndInRange) {
  const std::string text = std::string(kHead) +
                           "axes:\n  - path: u.v\n    uniform: [-0.3, 0.3]\n  - path: n.m\n    normal: {mean: 5, stddev: 2, min: 1, max: 8}\n"
                           "  - path: c.h\n    choice: [p, q, r]\nsamples: 200\nseed: {base: 11}\n";
  const auto a = expandCampaign(loadCampaign(writeCampaign("random_a", text)), "locoman", "o");
  const auto b = expandCampaign(loadCampaign(writeCampaign("random_b", text)), "locoman", "o");
  ASSERT_EQ(a.size(), 400u);
  std::set<std::string> choices;
  double lo = 1e9, hi = -1e9, sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].argv, b[i].argv);  // deterministic
    const double u = std::stod(a[i].axis_values[0]), n = std::stod(a[i].axis_values[1]);
    EXPECT_GE(u, -0.3);
    EXPECT_LE(u, 0.3);
    EXPECT_GE(n, 1.0);
    EXPECT_LE(n, 8.0);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += n;
    choices.insert(a[i].axis_values[2]);
    if (i % 2 == 1) {
      EXPECT_EQ(a[i].axis_values, a[i - 1].axis_values);  // paired
    }
  }
  EXPECT_LT(lo, -0.25);
  EXPECT_GT(hi, 0.25);
  EXPECT_NEAR(sum / 400.0, 5.0, 0.4);
  EXPECT_EQ(choices, (std::set<std::string>{"p", "q", "r"}));
  // Another base seed: other draws.
  std::string other = text;
  other.replace(other.find("base: 11"), 8, "base: 12");
  const auto c = expandCampaign(loadCampaign(writeCampaign("random_c", other)), "locoman", "o");
  EXPECT_NE(c[0].axis_values, a[0].axis_values);
  EXPECT_EQ(pointSeed(11, 0), a[0].seed);
  EXPECT_LT(pointSeed(11, 5), 1ull << 31);
}

TEST(CampaignResults, WilsonInterval) {
  const auto ci = wilsonInterval(8, 10);
  EXPECT_NEAR(ci.first, 0.4902, 1e-3);
  EXPECT_NEAR(ci.second, 0.9433, 1e-3);
  EXPECT_EQ(wilsonInterval(0, 0), std::make_pair(0.0, 1.0));
  EXPECT_NEAR(wilsonInterval(0, 20).second, 0.1611, 1e-3);
  EXPECT_DOUBLE_EQ(wilsonInterval(20, 20).second, 1.0);
}

TEST(CampaignResults, SummaryReadBack) {
  const RunResult ok = readRunResult(
      "{\"ok\": true, \"status\": \"succeeded\", \"reason\": \"\", \"state_hash\": \"abc\", \"metrics\": "
      "{\"a_m\": 1.5, \"tick_cpu_p50_us\": 3, \"b\": null}, \"aborted\": false, \"phases\": [\n"
      "{\"name\": \"stand\", \"type\": \"stand\", \"outcome\": \"succeeded\"},\n"
      "{\"name\": \"lift\", \"type\": \"lift\", \"outcome\": \"failed\"},\n"
      "{\"name\": \"carry\", \"type\": \"carry\", \"outcome\": \"not_run\"}], \"success\": true}");
  EXPECT_TRUE(ok.complete);
  EXPECT_TRUE(ok.success);
  EXPECT_EQ(ok.phase_reached, "1:lift");
  EXPECT_EQ(ok.metrics, (std::vector<std::pair<std::string, std::string>>{{"a_m", "1.5"}, {"b", ""}}));
  EXPECT_FALSE(readRunResult("").complete);
  EXPECT_FALSE(readRunResult("{\"ok\": false, \"failed\": true, \"error\": \"x\"}").complete);
  EXPECT_FALSE(readRunResult("{\"ok\": false, \"aborted\": true}").complete);
  EXPECT_FALSE(readRunResult("{\"ok\": tr").complete);
  RunResult f;
  f.status = "failed";
  f.reason = "phase 3 'lift' (lift) failed at t=4.5 s in sub-phase x: fall_pitch: |pitch| 0.7 rad above ...";
  EXPECT_EQ(failureClass(f), "phase 3 'lift' (lift) failed: fall_pitch");
}

}  // namespace
