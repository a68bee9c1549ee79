// Mission files: the shipped missions validate; every malformed file gives
// its exact file:line:key problems (all of them, at once); --set overrides.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "locoman/config/robot_config.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/planner/door_kinematics.hpp"

namespace locoman {
namespace {

constexpr double kTick = 0.001;

std::vector<std::string> problemsOf(const std::string& path, const std::vector<std::string>& sets = {}) {
  try {
    loadMission(path, parseConfigOverrides(sets), kTick);
  } catch (const MissionError& e) {
    return e.problems();
  }
  return {};
}

struct BadCase {
  const char* file;
  std::vector<std::string> problems;
};

class BadMission : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadMission, ReportsExactProblems) {
  const BadCase& c = GetParam();
  const std::string path = std::string("tests/data/missions/") + c.file;
  const auto got = problemsOf(path);
  std::vector<std::string> want;
  for (const auto& p : c.problems) want.push_back(path + p);
  EXPECT_EQ(got, want);
}

INSTANTIATE_TEST_SUITE_P(Files, BadMission, ::testing::Values(
    BadCase{"bad_unknown_phase.yaml", {":13: key 'phases[1].type': unknown phase 'jump' (phases: stand, approach, grasp, lift, carry, place, release, open_door, walk, wait)"}},
    BadCase{"bad_unknown_key.yaml", {":13: key 'phases[0].hieght_m': unknown key"}},
    BadCase{"bad_missing_name.yaml", {":1: key 'name': missing required key"}},
    BadCase{"bad_missing_object.yaml", {":13: key 'phases[1].object': missing required key"}},
    BadCase{"bad_wrong_type.yaml", {":16: key 'phases[1].lift_time_s': expected a number, got 'fast'"}},
    BadCase{"bad_timeout_list.yaml", {":13: key 'phases[0].timeout_s': expected a number, got a list", ":16: key 'phases[1].abort.max_abs_roll_rad': must be > 0, got 0"}},
    BadCase{"bad_negative_mass.yaml", {":14: key 'world.boxes[0].mass_kg': value -3 out of range [0.001, 1000]"}},
    BadCase{"bad_lift_time_zero.yaml", {":16: key 'phases[1].lift_time_s': must be > 0, got 0"}},
    BadCase{"bad_unknown_object.yaml", {":13: key 'phases[0].object': no object named 'crate' in the world (objects: payload)"}},
    BadCase{"bad_door_angle.yaml", {":14: key 'phases[0].target_angle_rad': 2 rad is past the door's hinge limit (open_limit_rad 1.6 rad)"}},
    BadCase{"bad_lift_before_grasp.yaml", {":13: key 'phases[1].type': lift needs a held object, but no grasp precedes it"}},
    BadCase{"bad_carry_after_release.yaml", {":15: key 'phases[2].type': carry needs a held object, but the object was released in phases[1]"}},
    BadCase{"bad_release_without_grasp.yaml", {":12: key 'phases[0].type': release needs a held object, but no grasp precedes it"}},
    BadCase{"bad_grasp_twice.yaml", {":14: key 'phases[1].type': grasp while the gripper already holds 'payload' (release it first)"}},
    BadCase{"bad_open_door_without_door.yaml", {":13: key 'phases[0].door': the world has no door"}},
    BadCase{"bad_walk_duration.yaml", {":14: key 'phases[0].duration_s': must be shorter than the phase's timeout_s (120 s); set timeout_s"}},
    BadCase{"bad_two_goals.yaml", {":14: key 'phases[0].pose': give either 'object' or 'pose', not both"}},
    BadCase{"bad_faults.yaml", {":18: key 'faults.arm_bus.controller.tx.drop_every_n': value 0 out of range [1, 1000000000]"}},
    BadCase{"bad_world_path.yaml", {":10: key 'world': cannot open world file 'config/world/nowhere.yaml'"}},
    BadCase{"bad_several.yaml", {":13: key 'phases[0].height_m': must be > 0, got -0.38", ":14: key 'phases[1].duration_s': missing required key", ":17: key 'phases[2].speed_mps': unknown key"}}),
    [](const ::testing::TestParamInfo<BadCase>& i) {
      const std::string n = i.param.file;
      return n.substr(0, n.find('.'));
    });

TEST(Mission, MessageListsEveryProblemOnItsOwnLine) {
  try {
    loadMission("tests/data/missions/bad_several.yaml", {}, kTick);
    FAIL() << "expected a MissionError";
  } catch (const MissionError& e) {
    ASSERT_EQ(e.problems().size(), 3u);
    EXPECT_EQ(std::string(e.what()), e.problems()[0] + "\n" + e.problems()[1] + "\n" + e.problems()[2]);
  }
}

TEST(Mission, DefaultMissionValidates) {
  const Mission m = loadMission("config/missions/default.yaml", {}, kTick);
  EXPECT_EQ(m.name, "default");
  EXPECT_EQ(m.configs.robot, "config/robot/aliengo.yaml");
  EXPECT_EQ(m.configs.locomotion, "config/controller/locomotion.yaml");
  ASSERT_EQ(m.world.boxes.size(), 1u);
  const BoxConfig& box = m.world.boxes[0];
  EXPECT_DOUBLE_EQ(box.mass_kg, 3.0);
  EXPECT_DOUBLE_EQ(box.position_m.x(), 1.5);
  EXPECT_DOUBLE_EQ(box.grasp_point_m.z(), 0.125);
  ASSERT_EQ(m.phases.size(), 8u);
  const PhaseKind kinds[] = {PhaseKind::kStand, PhaseKind::kApproach, PhaseKind::kGrasp, PhaseKind::kLift,
                             PhaseKind::kCarry, PhaseKind::kPlace,    PhaseKind::kRelease, PhaseKind::kStand};
  for (std::size_t i = 0; i < m.phases.size(); ++i) EXPECT_EQ(m.phases[i].kind, kinds[i]) << i;
  EXPECT_EQ(m.phases[1].walk_to.goal, GoalKind::kObject);
  EXPECT_EQ(m.phases[1].walk_to.object, 0);
  EXPECT_DOUBLE_EQ(m.phases[3].lift.height_m, 0.25);
  EXPECT_DOUBLE_EQ(m.phases[3].lift.lift_time_s, 1.5);
  EXPECT_EQ(m.phases[3].lift.lift_ticks, 1500u);
  EXPECT_EQ(m.phases[4].walk_to.goal, GoalKind::kDistance);
  EXPECT_DOUBLE_EQ(m.phases[4].walk_to.distance_m, 2.0);
  // Defaults fill what the mission leaves out, converted to ticks once.
  EXPECT_DOUBLE_EQ(m.phases[0].timeout_s, 8.0);
  EXPECT_EQ(m.phases[0].timeout_ticks, 8000u);
  EXPECT_DOUBLE_EQ(m.phases[0].abort.min_base_height_m, 0.20);
  EXPECT_EQ(m.safety.max_consecutive_solver_failures, 10);
  EXPECT_DOUBLE_EQ(m.default_stand_height_m, 0.38);
  EXPECT_FALSE(m.faults.arm_controller_set);
  // The gripper reaches the grasp point from the approach pose (docs in the file).
  const ArmConfig arm = loadRobotConfig(m.configs.robot).arm;
  const double hinge_z = m.phases[0].stand.height_m + arm.mount_m.z();
  const double drop = hinge_z - (box.position_m.z() + box.grasp_point_m.z());
  const double q = std::asin(drop / arm.link_length_m);
  EXPECT_NEAR(arm.mount_m.x() + arm.link_length_m * std::cos(q), m.phases[1].walk_to.standoff_m, 0.01);
  EXPECT_LT(q, arm.joint_max_rad);
  // Lifted by 0.25 m the grasp point is still within the arm's range.
  const double q_lifted = std::asin((drop - m.phases[3].lift.height_m) / arm.link_length_m);
  EXPECT_GT(q_lifted, arm.joint_min_rad);
}

TEST(Mission, DoorMissionValidates) {
  const Mission m = loadMission("config/missions/open_door.yaml", {}, kTick);
  EXPECT_TRUE(m.world.door.enabled);
  EXPECT_EQ(m.world_source, "config/world/door.yaml");
  ASSERT_EQ(m.phases.size(), 4u);
  const Phase& door = m.phases[2];
  EXPECT_EQ(door.kind, PhaseKind::kOpenDoor);
  // Past 60 degrees by more than the tolerance, the handle past its latch.
  EXPECT_GE(door.door.target_angle_rad - door.door.angle_tolerance_rad, M_PI / 3.0);
  EXPECT_GT(door.door.handle_angle_rad - door.door.handle_tolerance_rad, m.world.door.handle.latch_angle_rad);
  EXPECT_LE(door.door.handle_angle_rad, m.world.door.handle.max_rad);
  EXPECT_GT(door.door.crack_angle_rad, m.world.door.handle.relatch_door_angle_rad);
  EXPECT_EQ(door.door.close_ticks, 300u);
  EXPECT_EQ(door.door.release_ticks, 500u);
  EXPECT_EQ(m.phases[1].walk_to.goal, GoalKind::kPose);
  EXPECT_TRUE(m.phases[1].walk_to.pose_has_yaw);
}

TEST(Mission, DoorMissionApproachPoseReachesTheHandle) {
  const Mission m = loadMission("config/missions/open_door.yaml", {}, kTick);
  const OpenDoorParams& p = m.phases[2].door;
  // The lever grasp point as the simulator places the lever (door_kinematics.hpp).
  const Vec3 grasp = doorLeverPoint(doorModelFromWorld(m.world.door), 0.0, 0.0, p.lever_grasp_along_m,
                                    p.lever_grasp_standoff_m);
  const PlanarPose goal = m.phases[1].walk_to.pose;
  const double stand_z = m.phases[0].stand.height_m;
  const ArmConfig arm = loadRobotConfig(m.configs.robot).arm;
  const double q = std::asin((stand_z + arm.mount_m.z() - grasp.z()) / arm.link_length_m);
  // From the approach pose the level trunk reaches it with the arm alone, give
  // or take the few centimetres of trunk offset the pose optimisation adds
  // (inside locomotion.yaml's goal.max_body_offset_m, 0.1 m).
  EXPECT_NEAR(goal.x_m + arm.mount_m.x() + arm.link_length_m * std::cos(q), grasp.x(), 0.05);
  EXPECT_NEAR(goal.y_m, grasp.y(), 0.05);
  EXPECT_GT(q, arm.joint_min_rad);
}

TEST(Mission, DoorMissionBadSubPhaseParametersAreRejected) {
  const auto crack = problemsOf("config/missions/open_door.yaml", {"phases.2.target_angle_rad=0.05"});
  ASSERT_EQ(crack.size(), 1u);
  EXPECT_NE(crack[0].find("key 'phases[2].crack_angle_rad': must be below target_angle_rad (0.05 rad)"),
            std::string::npos)
      << crack[0];
  const auto relatch = problemsOf("config/missions/open_door.yaml", {"phases.2.crack_angle_rad=0.01"});
  ASSERT_EQ(relatch.size(), 1u);
  EXPECT_NE(relatch[0].find("must exceed the door's relatch_door_angle_rad"), std::string::npos) << relatch[0];
  const auto lever = problemsOf("config/missions/open_door.yaml", {"phases.2.lever_grasp_along_m=0.2"});
  ASSERT_EQ(lever.size(), 1u);
  EXPECT_NE(lever[0].find("lever_grasp_along_m': must lie on the lever"), std::string::npos) << lever[0];
  const auto push = problemsOf("config/missions/open_door.yaml",
                               {"phases.2.push_distance_from_hinge_m=1.2", "phases.2.push_height_m=3.0"});
  ASSERT_EQ(push.size(), 2u);
  EXPECT_NE(push[0].find("push_distance_from_hinge_m': must lie on the door"), std::string::npos) << push[0];
  EXPECT_NE(push[1].find("push_height_m': must lie on the door"), std::string::npos) << push[1];
  const auto time = problemsOf("config/missions/open_door.yaml", {"phases.2.turn_time_s=0"});
  ASSERT_EQ(time.size(), 1u);
  EXPECT_NE(time[0].find("turn_time_s': must be > 0"), std::string::npos) << time[0];
}

TEST(Mission, FaultsSectionIsStored) {
  const std::string text =
      "name: f\n"
      "configs: {robot: r, locomotion: l, mpc: m, stand: s, arm_driver: a, motor_dir: d}\n"
      "phase_defaults: config/missions/phase_defaults.yaml\n"
      "world: config/world/default.yaml\n"
      "faults:\n"
      "  arm_bus:\n"
      "    motor:\n"
      "      tx: {drop_every_n: 7}\n"
      "phases:\n"
      "  - {type: wait, duration_s: 0.5}\n";
  const Mission m = loadMissionFromString(text, "f.yaml", {}, kTick);
  EXPECT_FALSE(m.faults.arm_controller_set);
  EXPECT_TRUE(m.faults.arm_motor_set);
  EXPECT_EQ(m.faults.arm_motor.tx.drop_every_n, 7u);
  EXPECT_EQ(m.phases[0].timed.duration_ticks, 500u);
}

TEST(MissionOverrides, SetPhaseAndInlineWorldValues) {
  const Mission m = loadMission("config/missions/default.yaml",
                                parseConfigOverrides({"phases.3.lift_time_s=0.5", "world.boxes.0.mass_kg=8",
                                                      "phases.1.abort.max_abs_pitch_rad=0.3",
                                                      "world.boxes.0.size_m=[0.2, 0.2, 0.3]"}),
                                kTick);
  EXPECT_DOUBLE_EQ(m.phases[3].lift.lift_time_s, 0.5);
  EXPECT_EQ(m.phases[3].lift.lift_ticks, 500u);
  EXPECT_DOUBLE_EQ(m.world.boxes[0].mass_kg, 8.0);
  EXPECT_DOUBLE_EQ(m.world.boxes[0].size_m.z(), 0.3);
  EXPECT_DOUBLE_EQ(m.phases[1].abort.max_abs_pitch_rad, 0.3);
  EXPECT_DOUBLE_EQ(m.phases[1].abort.max_abs_roll_rad, 0.60);  // the rest of abort: still the defaults
  EXPECT_EQ(m.applied_overrides.size(), 4u);
}

TEST(MissionOverrides, WorldFileTakesWorldOverrides) {
  const Mission m = loadMission("config/missions/open_door.yaml",
                                parseConfigOverrides({"world.door.mass_kg=30", "phases.2.target_angle_rad=0.8"}), kTick);
  EXPECT_DOUBLE_EQ(m.world.door.mass_kg, 30.0);
  EXPECT_DOUBLE_EQ(m.phases[2].door.target_angle_rad, 0.8);
  // Validated the same way: past the hinge limit (1.6 rad of door.yaml).
  const auto p = problemsOf("config/missions/open_door.yaml", {"phases.2.target_angle_rad=1.7"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "config/missions/open_door.yaml (--set phases.2.target_angle_rad=1.7): key "
                  "'phases[2].target_angle_rad': 1.7 rad is past the door's hinge limit (open_limit_rad 1.6 rad)");
  const auto bad = problemsOf("config/missions/open_door.yaml", {"world.door.mass_kg.x=1", "world.boxes.3.mass_kg=1"});
  ASSERT_EQ(bad.size(), 2u);
  EXPECT_EQ(bad[0], "config/world/door.yaml (--set door.mass_kg.x=1): path 'door.mass_kg.x' does not exist "
                    "('door.mass_kg' is a value, not a mapping or list)");
  EXPECT_EQ(bad[1], "config/world/door.yaml (--set boxes.3.mass_kg=1): path 'boxes.3' does not exist ('boxes' has 0 "
                    "elements)");
  const auto w = problemsOf("config/missions/open_door.yaml", {"world.door.mass_kg=-1"});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "config/world/door.yaml (--set door.mass_kg=-1): key 'door.mass_kg': value -1 out of range [0.1, 500]");
}

TEST(MissionOverrides, WorldReplacedByAPathTakesTheWorldOverrides) {
  const Mission m = loadMission("config/missions/default.yaml",
                                parseConfigOverrides({"world=config/world/box_3kg.yaml", "world.boxes.0.mass_kg=5",
                                                      "phases.1.object=payload", "phases.2.object=payload"}),
                                kTick);
  EXPECT_EQ(m.world_source, "config/world/box_3kg.yaml");
  ASSERT_EQ(m.world.boxes.size(), 1u);
  EXPECT_EQ(m.world.boxes[0].name, "payload");
  EXPECT_DOUBLE_EQ(m.world.boxes[0].mass_kg, 5.0);
}

TEST(MissionOverrides, ConfigFileOverridesAreKeptForTheirFile) {
  const Mission m = loadMission("config/missions/default.yaml",
                                parseConfigOverrides({"robot.trunk.mass_kg=12", "mpc.mpc.horizon_steps=12",
                                                      "configs.stand=config/controller/stand.yaml"}),
                                kTick);
  ASSERT_EQ(m.config_overrides.size(), 2u);
  EXPECT_EQ(m.config_overrides[0].first, "robot");
  ASSERT_EQ(m.config_overrides[0].second.size(), 1u);
  EXPECT_EQ(m.config_overrides[0].second[0].path, "trunk.mass_kg");
  EXPECT_EQ(m.config_overrides[0].second[0].value, "12");
  EXPECT_EQ(m.config_overrides[1].first, "mpc");
  EXPECT_EQ(m.config_overrides[1].second[0].path, "mpc.horizon_steps");
}

TEST(MissionOverrides, BadValuesAndPathsAreNamed) {
  auto p = problemsOf("config/missions/default.yaml", {"phases.3.lift_time_s=0"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "config/missions/default.yaml (--set phases.3.lift_time_s=0): key 'phases[3].lift_time_s': must be > 0, got 0");
  p = problemsOf("config/missions/default.yaml", {"phases.3.lift_tme_s=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "config/missions/default.yaml (--set phases.3.lift_tme_s=1): key 'phases[3].lift_tme_s': unknown key");
  p = problemsOf("config/missions/default.yaml", {"phases.12.lift_time_s=1", "name.x=1", "phases.two.height_m=1"});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], "config/missions/default.yaml (--set phases.12.lift_time_s=1): path 'phases.12' does not exist "
                  "('phases' has 8 elements)");
  EXPECT_EQ(p[1], "config/missions/default.yaml (--set name.x=1): path 'name.x' does not exist "
                  "('name' is a value, not a mapping or list)");
  EXPECT_EQ(p[2], "config/missions/default.yaml (--set phases.two.height_m=1): 'phases' is a list; 'two' is not an index");
  p = problemsOf("config/missions/default.yaml", {"phases.1.object=crate"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], "config/missions/default.yaml (--set phases.1.object=crate): key 'phases[1].object': no object "
                  "named 'crate' in the world (objects: box)");
}

TEST(MissionOverrides, MalformedSpecs) {
  EXPECT_THROW(parseConfigOverride("phases.2.lift_time_s"), Error);
  EXPECT_THROW(parseConfigOverride("=1"), Error);
  EXPECT_THROW(parseConfigOverride("a..b=1"), Error);
  EXPECT_THROW(parseConfigOverride("a.b="), Error);
  const ConfigOverride o = parseConfigOverride("a.b=x=y");
  EXPECT_EQ(o.path, "a.b");
  EXPECT_EQ(o.value, "x=y");
}

TEST(MissionOverrides, ConfigFilesOfTheMission) {
  const MissionConfigFiles f = loadMissionConfigFiles(
      "config/missions/default.yaml", parseConfigOverrides({"configs.mpc=other.yaml", "robot.trunk_mass_kg=1"}));
  EXPECT_EQ(f.mpc, "other.yaml");
  EXPECT_EQ(f.robot, "config/robot/aliengo.yaml");
}

}  // namespace
}  // namespace locoman
