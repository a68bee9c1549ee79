// A campaign axis of labelled override sets (docs/campaigns.md, `sets:`): the
// values are labels, each giving a run its own list of --set overrides (several
// paths that move together, or none); the labels are the results' column.

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "locoman/campaign/campaign.hpp"
#include "locoman/core/error.hpp"
#include "support/program_runner.hpp"

namespace {

using namespace locoman::campaign;

std::string writeCampaign(const std::string& name, const std::string& text) {
  const auto dir = locoman::test::freshTempDir("campaign_sets_axis_test", name);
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

TEST(CampaignSetsAxis, EachLabelGivesItsOverrides) {
  const Campaign c = loadCampaign(writeCampaign(
      "expand", std::string(kHead) +
                    "axes:\n"
                    "  - name: door\n"
                    "    sets:\n"
                    "      - {label: 1.0x, set: []}\n"
                    "      - {label: 2.0x, set: [world.door.damping_nms_per_rad=30, world.door.spring_nm_per_rad=24]}\n"
                    "  - path: phases.0.timeout_s\n"
                    "    values: [1, 2]\n"));
  ASSERT_EQ(c.axes.size(), 2u);
  EXPECT_EQ(c.axes[0].kind, AxisKind::kSets);
  EXPECT_FALSE(c.axes[0].random());
  const auto runs = expandCampaign(c, "/bin/locoman", "out/c");
  ASSERT_EQ(runs.size(), 2u * 2u * 2u);
  EXPECT_EQ(runs[0].axis_values, (std::vector<std::string>{"1.0x", "1"}));
  EXPECT_EQ(commandLine(runs[0].argv),
            "/bin/locoman run tests/data/campaigns/stand_short.yaml --controller locomanip --set phases.0.timeout_s=1 "
            "--out out/c/runs/r00000");
  EXPECT_EQ(runs[5].axis_values, (std::vector<std::string>{"2.0x", "1"}));
  EXPECT_EQ(commandLine(runs[5].argv),
            "/bin/locoman run tests/data/campaigns/stand_short.yaml --controller baseline "
            "--set world.door.damping_nms_per_rad=30 --set world.door.spring_nm_per_rad=24 "
            "--set phases.0.timeout_s=1 --out out/c/runs/r00005");
}

TEST(CampaignSetsAxis, ErrorsNameFileLineAndKey) {
  const std::string label = loadError(
      "label", std::string(kHead) + "axes:\n  - name: p\n    sets:\n      - {label: a, set: []}\n      - {label: a, set: []}\n");
  EXPECT_NE(label.find("c.yaml:8: key 'axes[0].sets[1].label': 'a' labels another value"), std::string::npos) << label;
  const std::string bad = loadError("bad", std::string(kHead) + "axes:\n  - name: p\n    sets:\n      - {label: a, set: [nonsense]}\n");
  EXPECT_NE(bad.find("c.yaml:7: key 'axes[0].sets[0].set'"), std::string::npos) << bad;
  const std::string name = loadError("name", std::string(kHead) + "axes:\n  - sets:\n      - {label: a, set: []}\n");
  EXPECT_NE(name.find("key 'axes[0].name': missing required key"), std::string::npos) << name;
  const std::string clash = loadError(
      "clash", std::string(kHead) + "set: [a.b=1]\naxes:\n  - name: p\n    sets:\n      - {label: x, set: [a.b=2]}\n");
  EXPECT_NE(clash.find("key 'axes[0].sets': 'a.b' is already set"), std::string::npos) << clash;
  const std::string path = loadError(
      "path", std::string(kHead) + "axes:\n  - name: p\n    path: a.b\n    sets:\n      - {label: x, set: []}\n");
  EXPECT_NE(path.find("key 'axes[0].path': unknown key"), std::string::npos) << path;
}

}  // namespace
