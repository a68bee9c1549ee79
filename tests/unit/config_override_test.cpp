// --set dotted-path overrides: one mechanism for every configuration file.

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "locoman/config/config_node.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/config/world_config.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigOverride, RobotFileTakesOverrides) {
  const RobotConfig c = loadRobotConfig("config/robot/aliengo.yaml",
                                        parseConfigOverrides({"trunk.mass_kg=12.5", "arm.link_length_m=0.4"}));
  EXPECT_DOUBLE_EQ(c.trunk_mass_kg, 12.5);
  EXPECT_DOUBLE_EQ(c.arm.link_length_m, 0.4);
  EXPECT_DOUBLE_EQ(c.legs.thigh_length_m, 0.25);  // untouched
}

TEST(ConfigOverride, ValidatedLikeTheFileAndNamed) {
  const std::string e = errorOf(
      [] { loadRobotConfig("config/robot/aliengo.yaml", parseConfigOverrides({"trunk.mass_kg=banana"})); });
  EXPECT_EQ(e, "config/robot/aliengo.yaml (--set trunk.mass_kg=banana): key 'trunk.mass_kg': expected a number, "
               "got 'banana'");
  const std::string u =
      errorOf([] { loadRobotConfig("config/robot/aliengo.yaml", parseConfigOverrides({"arm.colour=red"})); });
  EXPECT_EQ(u, "config/robot/aliengo.yaml (--set arm.colour=red): key 'arm.colour': unknown key");
}

TEST(ConfigOverride, ListIndicesAndFlowValues) {
  const ConfigNode n = ConfigNode::loadString("a:\n  - {x: 1}\n  - {x: 2}\nv: [1, 2, 3]\n", "t.yaml",
                                              parseConfigOverrides({"a.1.x=5", "v=[4, 5, 6]", "b.c=true"}));
  const auto a = n.child("a").elements();
  EXPECT_DOUBLE_EQ(a[0].getDouble("x", 0, 10), 1.0);
  EXPECT_DOUBLE_EQ(a[1].getDouble("x", 0, 10), 5.0);
  EXPECT_DOUBLE_EQ(n.getVec3("v", 0, 10).z(), 6.0);
  EXPECT_TRUE(n.child("b").getBool("c"));
  n.finish();
}

TEST(ConfigOverride, ImpossiblePathsAreAllReported) {
  const std::string e = errorOf([] {
    ConfigNode::loadString("a:\n  - {x: 1}\ns: 3\n", "t.yaml",
                           parseConfigOverrides({"a.3.x=1", "s.t=1", "a.x=1", "v=[1, 2"}));
  });
  EXPECT_EQ(e,
            "t.yaml (--set a.3.x=1): path 'a.3' does not exist ('a' has 1 elements)\n"
            "t.yaml (--set s.t=1): path 's.t' does not exist ('s' is a value, not a mapping or list)\n"
            "t.yaml (--set a.x=1): 'a' is a list; 'x' is not an index\n"
            "t.yaml (--set v=[1, 2): value is not valid YAML: end of sequence flow not found");
}

// An override's value is checked like a file (duplicates, aliases), its
// syntax error first; the message names the override.
TEST(ConfigOverride, ValueIsCheckedLikeAFile) {
  EXPECT_EQ(errorOf([] {
              ConfigNode::loadString("q: 1\n", "t.yaml", parseConfigOverrides({"q={a: 1, a: 2}", "r=[&x 1, *x]", "s=[&x 1, *x"}));
            }),
            "t.yaml (--set q={a: 1, a: 2}):1: key 'a': duplicate key (first at line 1)\n"
            "t.yaml (--set r=[&x 1, *x]):1: YAML aliases (*name) are not supported\n"
            "t.yaml (--set s=[&x 1, *x): value is not valid YAML: end of sequence flow not found");
}

TEST(ConfigOverride, PrefixSplit) {
  const auto all = parseConfigOverrides({"robot.trunk_mass_kg=1", "phases.0.height_m=0.3", "robot=x"});
  const auto robot = overridesUnder(all, "robot");
  ASSERT_EQ(robot.size(), 1u);
  EXPECT_EQ(robot[0].path, "trunk_mass_kg");
  const auto rest = overridesNotUnder(all, {"robot"});
  ASSERT_EQ(rest.size(), 2u);
  EXPECT_EQ(rest[0].path, "phases.0.height_m");
  EXPECT_EQ(rest[1].path, "robot");
}

TEST(ConfigOverride, UnknownKeysListsEveryOne) {
  const ConfigNode n = ConfigNode::loadString("a: 1\nb: 2\nc: {d: 3, e: 4}\n", "t.yaml");
  n.getDouble("a", 0, 10);
  n.child("c").getDouble("d", 0, 10);
  const auto u = n.unknownKeys();
  ASSERT_EQ(u.size(), 2u);
  EXPECT_EQ(u[0].second, "t.yaml:2: key 'b': unknown key");
  EXPECT_EQ(u[1].second, "t.yaml:3: key 'c.e': unknown key");
}

TEST(WorldConfig, GraspPointAndRobotStart) {
  const WorldConfig w = loadWorldConfig("config/world/box_3kg.yaml");
  ASSERT_EQ(w.boxes.size(), 1u);
  EXPECT_DOUBLE_EQ(w.boxes[0].grasp_point_m.z(), 0.06);  // default: top-face centre of a 0.12 m box
  EXPECT_DOUBLE_EQ(w.robot_start.position_m.x(), 0.0);
  const WorldConfig moved = loadWorldConfig(
      "config/world/box_3kg.yaml",
      parseConfigOverrides({"robot_start={position_xy_m: [1.0, -2.0], yaw_rad: 0.5}",
                            "boxes.0.grasp_point_m=[0.0, 0.08, 0.0]"}));
  EXPECT_DOUBLE_EQ(moved.robot_start.position_m.y(), -2.0);
  EXPECT_DOUBLE_EQ(moved.robot_start.yaw_rad, 0.5);
  EXPECT_DOUBLE_EQ(moved.boxes[0].grasp_point_m.y(), 0.08);
  const std::string e = errorOf([] {
    loadWorldConfig("config/world/box_3kg.yaml", parseConfigOverrides({"boxes.0.grasp_point_m=[0.0, 0.0, 0.2]"}));
  });
  EXPECT_EQ(e, "config/world/box_3kg.yaml (--set boxes.0.grasp_point_m=[0.0, 0.0, 0.2]): key "
               "'boxes[0].grasp_point_m': must lie within the box (|offset| <= size_m / 2 on every axis)");
}

}  // namespace
}  // namespace locoman
