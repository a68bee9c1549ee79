// What the controller believes vs what the world is, in a run (issue 19, item 4): with the world's box
// heavier than the mission says, the physics change but the controller's planned manipulation force is
// the one for the believed mass; the mismatched run's log replays bit for bit (the belief travels in the
// header's mission text); a bad belief path is bad input (exit 2, file and key named, nothing runs).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "support/program_runner.hpp"

namespace locoman {
namespace {

using test::CommandResult;
using test::readFile;
using test::runLocoman;

const char* const kE2 = "config/missions/experiments/e2_lift_carry.yaml";
// E2: stand, grasp (the box within reach), lift 0.2 m in 2 s, carry: at this tick (3 s) the box is held.
constexpr int kLiftTick = 3000;
constexpr const char* kSeconds = "3.2";

struct BeliefRunResult {
  std::string dir;
  std::string state_hash;
  double force_z_n = NAN;
};

BeliefRunResult runE2(const std::string& name, const std::string& sets) {
  BeliefRunResult r;
  r.dir = test::freshTempDir("belief_run", name).string();
  const CommandResult c = runLocoman(std::string("run ") + kE2 + " --max-seconds " + kSeconds + " " + sets +
                                     " --out " + r.dir);
  EXPECT_NE(c.exit_code, 2) << c.output;
  r.state_hash = test::jsonString(readFile(r.dir + "/summary.json"), "state_hash");
  const CommandResult p = runLocoman("replay " + r.dir + "/run.lmlog --exec 'goto " + std::to_string(kLiftTick) +
                                     ";print out.diag.mission.manipulation_force_world_n'");
  const std::string key = "out.diag.mission.manipulation_force_world_n = ";
  const std::size_t at = p.output.find(key);
  EXPECT_NE(at, std::string::npos) << p.output;
  if (at != std::string::npos) {
    double x = 0, y = 0, z = 0;
    if (std::sscanf(p.output.c_str() + at + key.size(), "[%lf, %lf, %lf]", &x, &y, &z) == 3) r.force_z_n = z;
  }
  EXPECT_TRUE(std::isfinite(r.force_z_n)) << p.output;
  return r;
}

TEST(BeliefRun, ThePlannedForceFollowsTheBeliefNotTheWorld) {
  const BeliefRunResult told = runE2("told", "");                                                    // 5 kg, believed 5 kg
  const BeliefRunResult heavy = runE2("heavy", "--set world.boxes.0.mass_kg=7 --set belief.boxes.box.mass_kg=5");
  const BeliefRunResult known = runE2("known", "--set world.boxes.0.mass_kg=7");                      // 7 kg, believed 7 kg
  // The world differs: a different run.
  EXPECT_NE(heavy.state_hash, told.state_hash);
  // The plan is for what the controller believes: the 5 kg box's force, not the 7 kg one's (the force on
  // the robot, z down: about -49 N told, -50 N heavy but believed 5 kg, -66 N with 7 kg known).
  const double g = 9.81;
  EXPECT_GT(std::abs(known.force_z_n - told.force_z_n), 1.5 * g) << known.force_z_n << " " << told.force_z_n;
  EXPECT_LT(std::abs(heavy.force_z_n - told.force_z_n), 0.5 * std::abs(known.force_z_n - told.force_z_n))
      << "told " << told.force_z_n << ", heavy (believed 5) " << heavy.force_z_n << ", known " << known.force_z_n;
  // The mismatched run replays bit for bit: the belief is in the header's mission text.
  const CommandResult v = runLocoman("replay " + heavy.dir + "/run.lmlog --verify");
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("identical"), std::string::npos) << v.output;
}

TEST(BeliefRun, ABadBeliefPathIsBadInput) {
  const std::string out = test::freshTempDir("belief_run", "bad").string();
  const CommandResult c = runLocoman(std::string("run ") + kE2 + " --set belief.boxes.crate.mass_kg=1 --out " + out);
  EXPECT_EQ(c.exit_code, 2) << c.output;
  EXPECT_NE(c.output.find(std::string(kE2) + " (--set belief.boxes.crate.mass_kg=1): key 'belief.boxes.crate': no "
                                             "object named 'crate' in the world (objects: box)"),
            std::string::npos)
      << c.output;
  const CommandResult k = runLocoman(std::string("run ") + kE2 + " --set belief.boxes.box.mass=1 --out " + out);
  EXPECT_EQ(k.exit_code, 2) << k.output;
  EXPECT_NE(k.output.find("key 'belief.boxes.box.mass': unknown key"), std::string::npos) << k.output;
}

}  // namespace
}  // namespace locoman
