#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "locoman/config/config_node.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"

using namespace locoman;

namespace {

std::string robotText() {
  std::ifstream f("config/robot/aliengo.yaml");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

int lineOf(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

std::string errorOf(const std::string& text) {
  try {
    loadRobotConfigFromString(text, "robot.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Config, ShippedRobotLoads) {
  const RobotConfig c = loadRobotConfig("config/robot/aliengo.yaml");
  EXPECT_EQ(c.name, "aliengo");
  EXPECT_DOUBLE_EQ(c.legs.thigh_length_m, 0.25);
  EXPECT_DOUBLE_EQ(c.legs.calf.torque_limit_nm, 44.4);
  EXPECT_EQ(c.arm.actuator.model, "AK10-9");
}

TEST(Config, MissingKeyNamesFileLineAndKey) {
  const std::string text = replaceOnce(robotText(), "  thigh_length_m: 0.25\n", "");
  const std::string err = errorOf(text);
  EXPECT_NE(err.find("robot.yaml:"), std::string::npos) << err;
  EXPECT_NE(err.find("key 'legs.thigh_length_m'"), std::string::npos) << err;
  EXPECT_NE(err.find("missing"), std::string::npos) << err;
  // The line is that of the enclosing mapping's first key (legs:).
  EXPECT_NE(err.find(":" + std::to_string(lineOf(text, "  # Front-right hip")+1) + ":"), std::string::npos) << err;
}

TEST(Config, WrongTypeNamesFileLineAndKey) {
  const std::string text = replaceOnce(robotText(), "mass_kg: 11.644", "mass_kg: heavy");
  const std::string err = errorOf(text);
  EXPECT_NE(err.find("robot.yaml:" + std::to_string(lineOf(text, "mass_kg: heavy")) + ":"), std::string::npos)
      << err;
  EXPECT_NE(err.find("key 'trunk.mass_kg'"), std::string::npos) << err;
  EXPECT_NE(err.find("expected a number"), std::string::npos) << err;
}

TEST(Config, OutOfRangeNamesFileLineAndKey) {
  const std::string text = replaceOnce(robotText(), "torque_limit_nm: 44.4", "torque_limit_nm: -3");
  const std::string err = errorOf(text);
  EXPECT_NE(err.find("robot.yaml:" + std::to_string(lineOf(text, "torque_limit_nm: -3")) + ":"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("key 'legs.calf.torque_limit_nm'"), std::string::npos) << err;
  EXPECT_NE(err.find("out of range"), std::string::npos) << err;
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  const std::string text = replaceOnce(robotText(), "  link_length_m: 0.35", "  link_lenght_m: 0.35\n  link_length_m: 0.35");
  const std::string err = errorOf(text);
  EXPECT_NE(err.find("robot.yaml:" + std::to_string(lineOf(text, "link_lenght_m")) + ":"), std::string::npos)
      << err;
  EXPECT_NE(err.find("key 'arm.link_lenght_m'"), std::string::npos) << err;
  EXPECT_NE(err.find("unknown key"), std::string::npos) << err;
}

TEST(Config, WrongListLengthAndBadRange) {
  std::string err = errorOf(replaceOnce(robotText(), "size_m: [0.647, 0.15, 0.112]", "size_m: [0.647, 0.15]"));
  EXPECT_NE(err.find("key 'trunk.size_m'"), std::string::npos) << err;
  err = errorOf(replaceOnce(robotText(), "joint_limits_rad: [-0.873, 1.047]", "joint_limits_rad: [1.047, -0.873]"));
  EXPECT_NE(err.find("key 'legs.hip.joint_limits_rad'"), std::string::npos) << err;
  EXPECT_NE(err.find("min < max"), std::string::npos) << err;
}

TEST(Config, SyntaxErrorAndMissingFile) {
  std::string err = errorOf("name: x\ntrunk: [1, 2\n");
  EXPECT_NE(err.find("robot.yaml:"), std::string::npos) << err;
  EXPECT_NE(err.find("syntax"), std::string::npos) << err;
  try {
    loadRobotConfig("config/robot/does-not-exist.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does-not-exist.yaml"), std::string::npos);
  }
}

TEST(Config, GenericNodeAccessors) {
  const ConfigNode n = ConfigNode::loadString("a: 3\nb: true\nc: [1, 2, 3]\nd: {e: word}\n", "t.yaml");
  EXPECT_EQ(n.getInt("a", 0, 10), 3);
  EXPECT_TRUE(n.getBool("b"));
  EXPECT_EQ(n.getVec3("c", 0, 5), Vec3(1, 2, 3));
  EXPECT_EQ(n.child("d").getEnum("e", {"word", "other"}), "word");
  EXPECT_NO_THROW(n.finish());
  EXPECT_THROW(n.child("d").getEnum("e", {"other"}), Error);
  const ConfigNode m = ConfigNode::loadString("a: 3\nz: 1\n", "t.yaml");
  m.getInt("a", 0, 10);
  EXPECT_THROW(m.finish(), Error);
  EXPECT_THROW(m.getInt("a", 4, 10), Error);
  EXPECT_THROW(ConfigNode::loadString("x: 1.5\n", "t.yaml").getInt("x", 0, 3), Error);
}

TEST(Config, GripperGraspDistance) {
  EXPECT_DOUBLE_EQ(loadRobotConfig("config/robot/aliengo.yaml").gripper.grasp_distance_m, 0.04);
  const std::string bad = replaceOnce(robotText(), "grasp_distance_m: 0.04", "grasp_distance_m: -0.1");
  const std::string err = errorOf(bad);
  EXPECT_NE(err.find("gripper.grasp_distance_m"), std::string::npos) << err;
  EXPECT_NE(err.find("robot.yaml:" + std::to_string(lineOf(bad, "grasp_distance_m: -0.1"))), std::string::npos) << err;
  const std::string missing = errorOf(replaceOnce(robotText(), "  grasp_distance_m: 0.04\n", ""));
  EXPECT_NE(missing.find("key 'gripper'"), std::string::npos) << missing;  // the section is then empty
}
