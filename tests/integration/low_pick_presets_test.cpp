// The paper's E4 (issue 9) through the locoman program: the low box of
// config/missions/experiments/e4_low_pick.yaml (top face 0.12 m above the
// ground, out of the arm's reach at the stand height) picked and lifted with
// each pose weight preset. During the reach the pose optimisation's trunk
// reference differs as the paper describes: lower Q_p squats, lower Q_Theta
// pitches, the balanced weights do some of both; every preset lifts the box.

#include <gtest/gtest.h>

#include "support/program_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <filesystem>
#include <string>
#include <vector>

namespace {

// Outputs under the temporary folder (ctest points TMPDIR into the build folder), not under the
// source tree: two builds' suites running at once must not share output folders.
const std::string kOut = (std::filesystem::temp_directory_path() / "locoman_low_pick").string() + "/";

using locoman::test::CommandResult;
using locoman::test::readFile;
using locoman::test::jsonNumber;
using locoman::test::jsonString;
using locoman::test::runLocoman;

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) out.push_back(cell);
  return out;
}

/// The body references of the reach: over the rows of timeseries.csv in the
/// grasp phase (mission phase 1), the lowest trunk height reference and the
/// largest pitch reference (nose down positive).
struct ReachPose {
  double min_height_ref_m = std::numeric_limits<double>::infinity();
  double max_pitch_ref_rad = -std::numeric_limits<double>::infinity();
  int rows = 0;
};

ReachPose reachPose(const std::string& csv_path) {
  std::ifstream f(csv_path);
  std::string line;
  ReachPose r;
  if (!std::getline(f, line)) return r;
  const std::vector<std::string> head = splitCsv(line);
  auto col = [&](const char* name) {
    return static_cast<int>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  const int phase = col("phase"), height = col("ref_height_m"), pitch = col("ref_pitch_rad");
  const int n = static_cast<int>(head.size());
  if (phase >= n || height >= n || pitch >= n) return r;
  while (std::getline(f, line)) {
    const std::vector<std::string> c = splitCsv(line);
    if (static_cast<int>(c.size()) < n || std::stod(c[phase]) != 1.0) continue;
    r.min_height_ref_m = std::min(r.min_height_ref_m, std::stod(c[height]));
    r.max_pitch_ref_rad = std::max(r.max_pitch_ref_rad, std::stod(c[pitch]));
    ++r.rows;
  }
  return r;
}

TEST(LowPickPresets, EveryPresetLiftsTheLowBoxAndThePosesDifferAsThePaperSays) {
  const char* presets[] = {"baseline", "squat", "pitch", "mixed"};
  ReachPose pose[4];
  for (int i = 0; i < 4; ++i) {
    const std::string out = std::string(kOut + "e4_") + presets[i];
    const CommandResult r = runLocoman("run config/missions/experiments/e4_low_pick.yaml --set pose.pose.preset=" +
                                   std::string(presets[i]) + " --out " + out);
    ASSERT_EQ(r.exit_code, 0) << presets[i] << "\n" << r.output;
    const std::string s = readFile(out + "/summary.json");
    EXPECT_NE(s.find("\"success\": true"), std::string::npos) << presets[i];
    // The lift phase: 0.2 m within its 3 cm tolerance.
    EXPECT_GE(jsonNumber(s, "object_max_rise_m"), 0.17) << presets[i];
    pose[i] = reachPose(out + "/timeseries.csv");
    ASSERT_GT(pose[i].rows, 10) << presets[i];
    std::printf("[ info     ] %-8s reach: lowest trunk height ref %.3f m, largest pitch ref %.3f rad\n", presets[i],
                pose[i].min_height_ref_m, pose[i].max_pitch_ref_rad);
  }
  const ReachPose &base = pose[0], &squat = pose[1], &pitch = pose[2], &mixed = pose[3];
  // Lower Q_p: the trunk goes down to reach (measured 8 cm below the baseline) and does not pitch more.
  EXPECT_LT(squat.min_height_ref_m, base.min_height_ref_m - 0.03);
  EXPECT_LE(squat.max_pitch_ref_rad, base.max_pitch_ref_rad);
  // Lower Q_Theta (pitch): nose down instead (measured 0.23 rad against 0.12), at the baseline's height.
  EXPECT_GT(pitch.max_pitch_ref_rad, base.max_pitch_ref_rad + 0.04);
  EXPECT_GT(pitch.min_height_ref_m, squat.min_height_ref_m + 0.03);
  // Balanced: some of both, between the squat and the pitch.
  EXPECT_LT(mixed.min_height_ref_m, base.min_height_ref_m);
  EXPECT_GT(mixed.min_height_ref_m, squat.min_height_ref_m);
  EXPECT_GT(mixed.max_pitch_ref_rad, base.max_pitch_ref_rad);
  EXPECT_LT(mixed.max_pitch_ref_rad, pitch.max_pitch_ref_rad);
}

}  // namespace
