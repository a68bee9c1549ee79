// The world schema's low-friction ground patches (`ground.patches`,
// world_config.hpp): what a foot's contact uses, and the file:line:key errors.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "locoman/config/world_config.hpp"
#include "locoman/core/error.hpp"
#include "support/program_runner.hpp"

namespace locoman {
namespace {

std::string worldWith(const std::string& ground) {
  return test::readFile("config/world/default.yaml") + ground;
}

std::string errorOf(const std::string& text) {
  try {
    loadWorldConfigFromString(text, "w.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(WorldGroundPatch, AFootInsideAPatchGetsItsFrictionElsewhereTheGround) {
  const WorldConfig w = loadWorldConfigFromString(
      worldWith("ground:\n  patches:\n"
                "    - {name: ice, x_min_m: 0.3, x_max_m: 1.3, y_min_m: -1.0, y_max_m: 1.0, friction: 0.05}\n"
                "    - {name: wet, x_min_m: 1.0, x_max_m: 2.0, y_min_m: -1.0, y_max_m: 1.0, friction: 0.3}\n"),
      "w.yaml");
  ASSERT_EQ(w.ground_patches.size(), 2u);
  EXPECT_EQ(w.ground_patches[0].name, "ice");
  EXPECT_DOUBLE_EQ(groundFrictionAt(w, 0.5, 0.0), 0.05);
  EXPECT_DOUBLE_EQ(groundFrictionAt(w, 1.2, 0.0), 0.05);  // both contain it: the first
  EXPECT_DOUBLE_EQ(groundFrictionAt(w, 1.5, 0.0), 0.3);
  EXPECT_DOUBLE_EQ(groundFrictionAt(w, 0.0, 0.0), 0.8);   // the ground's (default.yaml)
  EXPECT_DOUBLE_EQ(groundFrictionAt(w, 0.5, 1.5), 0.8);
}

TEST(WorldGroundPatch, NoGroundSectionMeansAUniformGround) {
  const WorldConfig w = loadWorldConfigFromString(worldWith(""), "w.yaml");
  EXPECT_TRUE(w.ground_patches.empty());
  EXPECT_DOUBLE_EQ(groundFrictionAt(w, 0.5, 0.0), w.contact.ground_friction);
}

TEST(WorldGroundPatch, BadPatchesAreNamedByFileLineAndKey) {
  const std::string base = test::readFile("config/world/default.yaml");
  const int line = static_cast<int>(std::count(base.begin(), base.end(), '\n')) + 3;  // the patch's line
  const std::string empty_x =
      errorOf(worldWith("ground:\n  patches:\n"
                        "    - {name: a, x_min_m: 1.0, x_max_m: 1.0, y_min_m: 0.0, y_max_m: 1.0, friction: 0.1}\n"));
  EXPECT_NE(empty_x.find("w.yaml:" + std::to_string(line)), std::string::npos) << empty_x;
  EXPECT_NE(empty_x.find("x_max_m"), std::string::npos) << empty_x;
  const std::string mu = errorOf(
      worldWith("ground:\n  patches:\n"
                "    - {name: a, x_min_m: 0.0, x_max_m: 1.0, y_min_m: 0.0, y_max_m: 1.0, friction: -0.1}\n"));
  EXPECT_NE(mu.find("friction"), std::string::npos) << mu;
  const std::string twice = errorOf(
      worldWith("ground:\n  patches:\n"
                "    - {name: a, x_min_m: 0.0, x_max_m: 1.0, y_min_m: 0.0, y_max_m: 1.0, friction: 0.1}\n"
                "    - {name: a, x_min_m: 2.0, x_max_m: 3.0, y_min_m: 0.0, y_max_m: 1.0, friction: 0.1}\n"));
  EXPECT_NE(twice.find("duplicate ground patch name 'a'"), std::string::npos) << twice;
  const std::string unknown = errorOf(
      worldWith("ground:\n  patches:\n"
                "    - {name: a, x_min_m: 0.0, x_max_m: 1.0, y_min_m: 0.0, y_max_m: 1.0, friction: 0.1, mu: 2}\n"));
  EXPECT_NE(unknown.find("mu"), std::string::npos) << unknown;
  const std::string missing =
      errorOf(worldWith("ground:\n  patches:\n    - {name: a, x_min_m: 0.0, x_max_m: 1.0, friction: 0.1}\n"));
  EXPECT_NE(missing.find("y_min_m"), std::string::npos) << missing;
}

}  // namespace
}  // namespace locoman
