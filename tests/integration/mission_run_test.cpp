// Whole missions through the locoman program (`locoman run`): the default
// mission lifts and carries its box, a lift is deterministic, the cheapest
// claim checks of the paper's E1, E2 (8 kg) and E3 (0.25 s), bad input exits 2
// before anything runs, and the door mission opens its door (E5).

#include <gtest/gtest.h>

#include "support/program_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <filesystem>
#include <string>

namespace {

// Outputs under the temporary folder (ctest points TMPDIR into the build folder), not under the
// source tree: two builds' suites running at once must not share output folders.
const std::string kOut = (std::filesystem::temp_directory_path() / "locoman_mission_run").string() + "/";

using locoman::test::CommandResult;
using locoman::test::readFile;
using locoman::test::jsonNumber;
using locoman::test::jsonString;
using locoman::test::runLocoman;

TEST(MissionRun, DefaultMissionLiftsCarriesAndPlacesTheBox) {
  const std::string out = kOut + "mission_default";
  const CommandResult r = runLocoman("run config/missions/default.yaml --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_NE(s.find("\"success\": true"), std::string::npos) << s;
  EXPECT_EQ(jsonString(s, "controller"), "locomanip");
  // Lifted by the commanded 0.25 m (within the phase's 3 cm tolerance) and carried about 2 m.
  EXPECT_GE(jsonNumber(s, "object_max_rise_m"), 0.22);
  EXPECT_GE(jsonNumber(s, "object_carry_distance_m"), 1.8);
  EXPECT_EQ(jsonNumber(s, "arm_fault_flags"), 0.0);
  // Every phase succeeded, in order, and each transition was printed.
  for (const char* phase : {"stand", "approach", "grasp", "lift", "carry", "place", "release"}) {
    EXPECT_NE(r.output.find(std::string("phase_succeeded  phase")), std::string::npos);
    EXPECT_NE(s.find(std::string("\"name\": \"") + phase + "\""), std::string::npos) << phase;
  }
  EXPECT_EQ(s.find("\"outcome\": \"failed\""), std::string::npos) << s;
  EXPECT_NE(r.output.find("mission_succeeded"), std::string::npos);
  // The outputs of the --out contract.
  for (const char* f : {"/timeseries.csv", "/can.log", "/view.json"})
    EXPECT_FALSE(readFile(out + f).empty()) << f;
  const std::string ts = readFile(out + "/timeseries.csv");
  EXPECT_EQ(ts.rfind("t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad", 0), 0u);
  EXPECT_NE(ts.find("object_z_m"), std::string::npos);
  EXPECT_NE(ts.find("fm_z_n"), std::string::npos);
}

TEST(MissionRun, LiftRunsAreBitIdenticalAndBothControllersLift) {
  const CommandResult a = runLocoman("run config/missions/experiments/e1_lift_3kg.yaml --out " + kOut + "mission_e1_a");
  const CommandResult b = runLocoman("run config/missions/experiments/e1_lift_3kg.yaml --out " + kOut + "mission_e1_b");
  const CommandResult c = runLocoman(
      "run config/missions/experiments/e1_lift_3kg.yaml --controller baseline --out " + kOut + "mission_e1_base");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  // The baseline finishes the mission, then falls in the post-mission hold (tests/integration/post_mission_test.cpp).
  ASSERT_EQ(c.exit_code, 1) << c.output;
  const std::string sa = readFile(kOut + "mission_e1_a/summary.json");
  const std::string sb = readFile(kOut + "mission_e1_b/summary.json");
  const std::string sc = readFile(kOut + "mission_e1_base/summary.json");
  EXPECT_EQ(jsonString(sa, "state_hash"), jsonString(sb, "state_hash"));
  EXPECT_EQ(readFile(kOut + "mission_e1_a/timeseries.csv"), readFile(kOut + "mission_e1_b/timeseries.csv"));
  EXPECT_NE(jsonString(sa, "state_hash"), jsonString(sc, "state_hash"));  // the controllers really differ
  EXPECT_GE(jsonNumber(sa, "object_max_rise_m"), 0.15);
  EXPECT_GE(jsonNumber(sc, "object_max_rise_m"), 0.15);
  // The planning pipeline published its cycles and none ran late.
  EXPECT_GT(jsonNumber(sa, "planning_cycles_published"), 50.0);
  EXPECT_EQ(jsonNumber(sa, "planning_cycles_late"), 0.0);
  // E1 (issue 8/9): the loco-manipulation controller's max CoM height and pitch
  // errors are at most half the baseline's.
  EXPECT_LE(jsonNumber(sa, "max_com_height_error_m"), 0.5 * jsonNumber(sc, "max_com_height_error_m"));
  EXPECT_LE(jsonNumber(sa, "max_pitch_error_rad"), 0.5 * jsonNumber(sc, "max_pitch_error_rad"));
}

// E2 at 8 kg (the paper's payload, half the robot's weight class): lifted and
// carried 2 m by locomanip. E3 at 0.25 s with 10 kg: the planner variant keeps
// balance over the whole run and the fixed quasi-static force fails (it falls
// in the post-mission hold, as the paper's "fails at 0.25 s"; docs/results.md E3).
TEST(MissionRun, HeavyLiftCarryAndFastLiftClaims) {
  const CommandResult e2 = runLocoman(
      "run config/missions/experiments/e2_lift_carry.yaml --set world.boxes.0.mass_kg=8 --out " + kOut + "mission_e2_8kg");
  ASSERT_EQ(e2.exit_code, 0) << e2.output;
  const std::string s2 = readFile(kOut + "mission_e2_8kg/summary.json");
  EXPECT_EQ(jsonString(s2, "controller"), "locomanip");
  EXPECT_GE(jsonNumber(s2, "object_max_rise_m"), 0.17);
  EXPECT_GE(jsonNumber(s2, "object_carry_distance_m"), 1.8);
  const CommandResult p = runLocoman(
      "run config/missions/experiments/e3_dynamic_lift_10kg.yaml --set phases.2.lift_time_s=0.25 "
      "--out " + kOut + "mission_e3_planner");
  const CommandResult f = runLocoman(
      "run config/missions/experiments/e3_dynamic_lift_10kg.yaml --set phases.2.lift_time_s=0.25 "
      "--controller fixed_force --out " + kOut + "mission_e3_fixed");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  const std::string sp = readFile(kOut + "mission_e3_planner/summary.json");
  const std::string sf = readFile(kOut + "mission_e3_fixed/summary.json");
  EXPECT_EQ(f.exit_code, 1) << f.output;
  EXPECT_NE(jsonString(sf, "status"), "succeeded") << sf;
  EXPECT_GE(jsonNumber(sf, "max_pitch_error_rad"), 2.0 * jsonNumber(sp, "max_pitch_error_rad"));
}

TEST(MissionRun, BadMissionExitsTwoAndRunsNothing) {
  const CommandResult r = runLocoman("run tests/data/missions/bad_unknown_phase.yaml --out " + kOut + "mission_bad");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("tests/data/missions/bad_unknown_phase.yaml:"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("mission_started"), std::string::npos);
  const CommandResult o = runLocoman("run config/missions/default.yaml --set phases.3.lift_time_s=-1 --out " + kOut + "mission_bad");
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("lift_time_s"), std::string::npos) << o.output;
  const CommandResult c = runLocoman("run config/missions/default.yaml --controller nope --out " + kOut + "mission_bad");
  EXPECT_EQ(c.exit_code, 2) << c.output;
  EXPECT_NE(c.output.find("locomanip, baseline or fixed_force"), std::string::npos) << c.output;
}

// Paper E5: the door mission opens the heavy, resistant door. Every open_door
// sub-phase is reached in order (grasp the lever, turn it by rolling the
// trunk, crack the door through the held handle, let go, reach the push point,
// push), the door is measured in the simulator past 60 degrees, and no robot
// part touched the door frame on the way. With the realistic sensors (the
// default profile) and the estimator in the loop; its velocity error stays in
// the target in the door mission too (the crack no longer relatches
// the door against the rigid grasp: docs/estimation.md).
TEST(MissionRun, DoorMissionTurnsTheHandleAndPushesTheDoorPastSixtyDegrees) {
  const CommandResult r = runLocoman("run config/missions/open_door.yaml --out " + kOut + "mission_door");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string s = readFile(kOut + "mission_door/summary.json");
  EXPECT_NE(s.find("\"success\": true"), std::string::npos) << s;
  EXPECT_EQ(jsonString(s, "controller"), "locomanip");
  EXPECT_GE(jsonNumber(s, "door_max_angle_rad"), 1.047) << s;
  EXPECT_EQ(jsonNumber(s, "door_frame_contact_ticks"), 0.0) << s;
  EXPECT_LE(jsonNumber(s, "velocity_xy_rms_mps"), 0.05) << s;
  // With the estimator in the loop a few planning cycles end late (2 of them, realistic sensors).
  EXPECT_LE(jsonNumber(s, "planning_cycles_late"), 3.0);
  EXPECT_EQ(s.find("\"outcome\": \"failed\""), std::string::npos) << s;
  // The sub-phases, in order, each printed as it started.
  std::size_t at = 0;
  for (const char* sub : {"reach", "close", "turn_handle", "crack_door", "release_handle", "reach_push", "push"}) {
    const std::size_t next = r.output.find(std::string("open_door / ") + sub + "  (", at);
    ASSERT_NE(next, std::string::npos) << sub << "\n" << r.output;
    at = next;
  }
  EXPECT_NE(r.output.find("mission_succeeded"), std::string::npos);
  // The trunk rolled to turn the handle (the roll reference of the turn reached past 0.2 rad).
  const std::string ts = readFile(kOut + "mission_door/timeseries.csv");
  std::istringstream lines(ts);
  std::string line;
  std::getline(lines, line);
  int roll_col = -1, col = 0;
  for (std::size_t a = 0, b; a <= line.size(); a = b + 1, ++col) {
    b = line.find(',', a);
    if (b == std::string::npos) b = line.size();
    if (line.substr(a, b - a) == "roll_rad") roll_col = col;
  }
  ASSERT_GE(roll_col, 0);
  double min_roll = 0.0;
  while (std::getline(lines, line)) {
    std::istringstream cells(line);
    std::string cell;
    for (int c = 0; std::getline(cells, cell, ','); ++c)
      if (c == roll_col) min_roll = std::min(min_roll, std::stod(cell));
  }
  EXPECT_LT(min_roll, -0.2);
}

}  // namespace
