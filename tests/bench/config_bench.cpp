// Configuration loading: the strict YAML loader (ConfigNode: parse, checks,
// tree) on shipped files, and a whole loader (the robot file) on top of it. Start-up cost,
// and the work each fuzz execution of a YAML target does.
#include <benchmark/benchmark.h>

#include <string>

#include "locoman/config/config_node.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/input_file.hpp"

namespace {

std::string shipped(const char* path) { return locoman::readInputFile(path, locoman::kMaxConfigFileBytes, "bench"); }

void configLoad(benchmark::State& s, const char* path) {
  const std::string text = shipped(path);
  for (auto _ : s) {
    const locoman::ConfigNode root = locoman::ConfigNode::loadString(text, path);
    benchmark::DoNotOptimize(root.keys().size());
  }
  s.SetBytesProcessed(static_cast<std::int64_t>(s.iterations() * text.size()));
}

void BM_ConfigLoad_Robot(benchmark::State& s) { configLoad(s, "config/robot/aliengo.yaml"); }
void BM_ConfigLoad_PhaseDefaults(benchmark::State& s) { configLoad(s, "config/missions/phase_defaults.yaml"); }

void BM_RobotConfigLoad(benchmark::State& s) {
  const std::string text = shipped("config/robot/aliengo.yaml");
  for (auto _ : s) benchmark::DoNotOptimize(locoman::loadRobotConfigFromString(text, "aliengo.yaml"));
}

}  // namespace

BENCHMARK(BM_ConfigLoad_Robot);
BENCHMARK(BM_ConfigLoad_PhaseDefaults);
BENCHMARK(BM_RobotConfigLoad);
