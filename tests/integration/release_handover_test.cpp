// The release hands the held weight over to the surface (heldWeightFraction, manipulation_context.hpp):
// once the place has set the box down and the gripper opens, the controller stops planning and feeding
// forward the box's weight, smoothly. E2 with 8 kg believed and a 5.6 kg box (-30 %) planned a carry of
// the full believed weight until the release ended (about -77 N at the gripper with the box on the
// ground), stepped to 0 when the mission ended, and fell about 1 s into the post-mission hold.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "support/program_runner.hpp"

namespace locoman {
namespace {

using test::CommandResult;
using test::readFile;
using test::runLocoman;

const char* const kE2 = "config/missions/experiments/e2_lift_carry.yaml";
constexpr int kReleasePhase = 5;  // E2's phases: stand, grasp, lift, carry, place, release

struct Row {
  int phase = -1;
  double force_z_n = NAN;
  double arm_tau_ff_nm = NAN;
};

std::vector<Row> readTrace(const std::string& csv) {
  std::vector<Row> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // cycle,time_s,paths...
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    if (cells.size() < 5 || cells[2].empty() || cells[3].empty() || cells[4].empty()) continue;
    rows.push_back({std::atoi(cells[2].c_str()), std::atof(cells[3].c_str()), std::atof(cells[4].c_str())});
  }
  return rows;
}

TEST(ReleaseHandover, ABoxLighterThanBelievedIsSetDownWithoutAFall) {
  const std::string dir = test::freshTempDir("release_handover", "e2_minus30").string();
  const CommandResult c = runLocoman(std::string("run ") + kE2 +
                                     " --set belief.boxes.box.mass_kg=8.0 --set world.boxes.0.mass_kg=5.6 --out " + dir);
  // The whole run succeeds: the 3 s post-mission hold included (before: fell_after_mission, exit 1).
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_EQ(test::jsonString(readFile(dir + "/summary.json"), "status"), "succeeded") << c.output;

  const std::string csv = dir + "/trace.csv";
  const CommandResult t = runLocoman("export " + dir +
                                     "/run.lmlog --trace out.phase,out.diag.mission.manipulation_force_world_n[2],"
                                     "out.diag.mission.arm_tau_ff_nm --csv " + csv);
  ASSERT_EQ(t.exit_code, 0) << t.output;
  const std::vector<Row> rows = readTrace(readFile(csv));
  std::size_t first = rows.size(), last = rows.size();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].phase != kReleasePhase) continue;
    if (first == rows.size()) first = i;
    last = i;
  }
  ASSERT_LT(first, rows.size()) << "no release phase in the trace";
  ASSERT_LT(last + 1, rows.size()) << "the run ends in the release";
  // At the release's start the believed weight is still planned (8 kg: about -78 N on the robot)...
  EXPECT_LT(rows[first].force_z_n, -50.0);
  // ...at its end it has been handed over: nothing of it is left (before: about -77 N), in the MPC's
  // manipulation force nor in the arm's feed-forward.
  EXPECT_LT(std::abs(rows[last].force_z_n), 5.0) << rows[last].force_z_n;
  EXPECT_LT(std::abs(rows[last].arm_tau_ff_nm), 3.0) << rows[last].arm_tau_ff_nm;
  // No step in the force through the release and into the post-mission hold (before: -77 N to 0 in a tick).
  double max_step_n = 0.0;
  for (std::size_t i = first; i <= last; ++i)
    max_step_n = std::max(max_step_n, std::abs(rows[i + 1].force_z_n - rows[i].force_z_n));
  EXPECT_LT(max_step_n, 10.0);
}

}  // namespace
}  // namespace locoman
