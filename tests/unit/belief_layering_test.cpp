// The controller never reads the simulator's world (issue 19, "what the controller believes vs what
// the world is"): outside the places that load the world or build the belief from it, no controller
// source names the world schema's types or reads a mission's `world`. The controller's object and
// door models are Mission::belief (mission/belief.hpp); the world reaches it only as sensor data
// (CycleInput). A mismatched run that proves the same in behaviour: mission_belief_test.cpp
// (the planned force follows the belief) and belief_run_test.cpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

/// Where the world schema may be named: the schema itself, the mission loader that reads the world
/// and builds the belief from it, the planner's door model conversion the belief uses, and the
/// program that builds the simulator from the mission (src/cli), and the controller setup that
/// src/cli and replay share (replay/controller_setup.cpp: it checks the world's box count against
/// the observation slots the simulator fills, and starts the estimator where the mission places the
/// robot, as an operator would tell it).
const std::vector<std::string> kAllowed = {
    "include/locoman/config/",          "src/config/",
    "include/locoman/mission/mission.hpp", "src/mission/mission.cpp",
    "include/locoman/mission/belief.hpp",  "src/mission/belief.cpp",
    "include/locoman/planner/object_task.hpp", "src/planner/object_model.cpp",
    "src/cli/", "src/replay/controller_setup.cpp"};

bool allowed(const std::string& path) {
  for (const auto& a : kAllowed)
    if (path.find(a) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(BeliefLayering, ControllerCodeDoesNotReadTheWorld) {
  const std::regex world(R"(\b(WorldConfig|BoxConfig|DoorConfig|DoorHandleConfig|doorModelFromWorld)\b|\.world\.|world_config\.hpp)");
  std::vector<fs::path> files;
  for (const char* root : {"include/locoman", "src"})
    for (const auto& e : fs::recursive_directory_iterator(root))
      if (e.is_regular_file() && (e.path().extension() == ".hpp" || e.path().extension() == ".cpp"))
        files.push_back(e.path());
  std::sort(files.begin(), files.end());
  int scanned = 0;
  for (const auto& f : files) {
    const std::string path = f.generic_string();
    if (allowed(path)) continue;
    ++scanned;
    std::ifstream in(f);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      const auto c = line.find("//");
      const std::string code = c == std::string::npos ? line : line.substr(0, c);
      EXPECT_FALSE(std::regex_search(code, world))
          << path << ":" << n << ": controller code reads the simulator's world (use Mission::belief): " << line;
    }
  }
  // The folders of the controller were scanned (not an empty or moved tree).
  EXPECT_GT(scanned, 100);
}

TEST(BeliefLayering, TheCheckFindsAWorldRead) {
  // The pattern catches the reads this issue removed (a check that cannot fail proves nothing).
  const std::regex world(R"(\b(WorldConfig|BoxConfig|DoorConfig|DoorHandleConfig|doorModelFromWorld)\b|\.world\.|world_config\.hpp)");
  for (const char* code : {"  return mission.world.boxes[i].mass_kg;", "s.door_model = doorModelFromWorld(d);",
                           "const BoxConfig& box = b;", "#include \"locoman/config/world_config.hpp\""})
    EXPECT_TRUE(std::regex_search(std::string(code), world)) << code;
  for (const char* code : {"  return mission.belief.boxes[i].mass_kg;", "Vec3 gripper_world_m;", "frame_world"})
    EXPECT_FALSE(std::regex_search(std::string(code), world)) << code;
}
