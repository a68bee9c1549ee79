// The texts a run log's header stores so a replay rebuilds what ran without
// the disk: ConfigNode::textWithOverrides (a file after --set) and the
// mission loader's sources and file reader (world and phase defaults files
// served from memory).

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "locoman/config/config_node.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/mpc/convex_mpc.hpp"

namespace locoman {
namespace {

constexpr double kTick = 0.001;

std::string readFile(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(TextWithOverrides, WithoutOverridesIsTheTextItself) {
  const std::string text = "# a comment\na: 1\nb: {c: [1, 2]}\n";
  EXPECT_EQ(ConfigNode::textWithOverrides(text, "x.yaml", {}), text);
}

TEST(TextWithOverrides, LoadsToTheSameValuesAsTheOverriddenFile) {
  const std::string path = "config/controller/mpc.yaml";
  const std::vector<ConfigOverride> ov =
      parseConfigOverrides({"mpc.force_weight=2.5e-5", "mpc.state_weights=[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]"});
  const std::string text = ConfigNode::textWithOverrides(readFile(path), path, ov);
  EXPECT_EQ(text.rfind("# " + path + " with --set mpc.force_weight=2.5e-5 --set mpc.state_weights=", 0), 0u) << text;
  const MpcConfig direct = loadMpcConfig(path, ov);
  const MpcConfig logged = loadMpcConfigFromString(text, path);
  EXPECT_EQ(logged.force_weight, direct.force_weight);
  EXPECT_EQ(logged.force_weight, 2.5e-5);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(logged.state_weights[i], direct.state_weights[i]) << i;
  EXPECT_EQ(logged.horizon, direct.horizon);
  EXPECT_EQ(logged.dt_s, direct.dt_s);
  EXPECT_EQ(logged.mu, direct.mu);
}

TEST(TextWithOverrides, ABadOverrideStillNamesItself) {
  try {
    ConfigNode::textWithOverrides("a: {b: 1}\n", "x.yaml", parseConfigOverrides({"a.b.c=2"}));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--set a.b.c=2"), std::string::npos) << e.what();
  }
}

TEST(MissionSources, HoldEveryFileAfterItsOverrides) {
  const Mission m = loadMission("config/missions/open_door.yaml", parseConfigOverrides({"phases.0.height_m=0.36"}), kTick);
  ASSERT_EQ(m.sources.size(), 3u);
  EXPECT_EQ(m.sources[0].role, "mission");
  EXPECT_NE(m.sources[0].text.find("--set phases.0.height_m=0.36"), std::string::npos);
  bool world = false, defaults = false;
  for (const MissionSourceText& s : m.sources) {
    if (s.role == "world") {
      world = true;
      EXPECT_EQ(s.path, m.world_source);
      EXPECT_EQ(s.text, readFile(m.world_source));  // no world.* override: the file itself
    }
    if (s.role == "phase_defaults") {
      defaults = true;
      EXPECT_EQ(s.text, readFile(m.phase_defaults_source));
    }
  }
  EXPECT_TRUE(world);
  EXPECT_TRUE(defaults);
}

TEST(MissionSources, AMissionLoadsFromItsSourcesAloneToTheSameMission) {
  const Mission a = loadMission("config/missions/open_door.yaml", parseConfigOverrides({"phases.0.height_m=0.36"}), kTick);
  int reads = 0;
  const MissionFileReader from_sources = [&](const std::string& path) -> std::string {
    ++reads;
    for (const MissionSourceText& s : a.sources)
      if (s.role != "mission" && s.path == path) return s.text;
    throw Error("no text for " + path);
  };
  const Mission b = loadMissionFromString(a.sources[0].text, a.source, {}, kTick, from_sources);
  EXPECT_EQ(reads, 2);  // the world file and the phase defaults, nothing from the disk
  ASSERT_EQ(a.phases.size(), b.phases.size());
  for (std::size_t i = 0; i < a.phases.size(); ++i) {
    EXPECT_EQ(a.phases[i].name, b.phases[i].name);
    EXPECT_EQ(a.phases[i].kind, b.phases[i].kind);
    EXPECT_EQ(a.phases[i].timeout_ticks, b.phases[i].timeout_ticks);
    EXPECT_EQ(a.phases[i].stand.height_m, b.phases[i].stand.height_m);
  }
  EXPECT_EQ(b.phases[0].stand.height_m, 0.36);
  EXPECT_EQ(a.world.door.enabled, b.world.door.enabled);
  EXPECT_EQ(a.world.door.width_m, b.world.door.width_m);
  EXPECT_EQ(a.safety.max_consecutive_solver_failures, b.safety.max_consecutive_solver_failures);
}

TEST(MissionSources, AMissingWorldTextIsAnErrorNamingIt) {
  const Mission a = loadMission("config/missions/open_door.yaml", {}, kTick);
  const MissionFileReader nothing = [](const std::string& path) -> std::string { throw Error("no text for " + path); };
  try {
    loadMissionFromString(a.sources[0].text, a.source, {}, kTick, nothing);
    FAIL() << "no error";
  } catch (const MissionError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open world file '" + a.world_source + "'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace locoman
