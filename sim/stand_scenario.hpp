#pragma once
/// @file
/// The stand scenario: the robot starts crouched at rest on the ground, stands
/// up to the configured height with the joint PD of StandController, and holds.

#include <csignal>
#include <functional>
#include <optional>
#include <string>

#include "locoman/replay/run_log_writer.hpp"
#include "locoman/runtime/run_report.hpp"
#include "sim/scenario.hpp"

namespace locoman::sim {

/// Where a stand run writes its outputs (empty: not written).
struct StandOutputPaths {
  std::string can_log;  ///< the arm's CAN traffic as a candump log
  std::string view;     ///< ViewRecorder's view data (view.json)
  std::string run_log;  ///< the run log (replay/run_log_writer.hpp)
};

struct StandScenarioOptions {
  ScenarioFiles files;
  std::string stand_config = "config/controller/stand.yaml";
  double seconds = 10.0;
  /// Height must stay within this of the target from `settle_s` after the stand-up.
  double height_tolerance_m = 0.01;
  double settle_s = 0.5;
  /// When set, the arm's CAN traffic is written here as a candump log.
  std::string can_log_path;
  /// When set, a ViewRecorder samples the run and writes its view data here (view.json).
  std::string view_path;
  /// When set, the run log (replay/run_log_writer.hpp) is written here.
  std::string run_log_path;
  replay::RunLogOptions run_log;
  std::string command_line;  ///< recorded in the run log's header
  /// The sensor models (none: ideal readings).
  std::optional<PlantSensors> sensors;
  std::vector<ConfigOverride> estimation_overrides;  ///< `--set estimation.*` (config/controller/estimation.yaml)
  /// Adds what else the run log's header records (the sensor profile text and seed).
  std::function<void(replay::LogHeader&)> add_to_header;
  /// Ends the run early when non-zero (a signal handler's flag); the log is closed as stopped.
  const volatile std::sig_atomic_t* stop_flag = nullptr;
  /// When set, called once every input is loaded and validated (the scenario
  /// is built) and before any output is opened; it opens the caller's output
  /// folder (runtime/output_dir.hpp), so bad input never touches it, and its
  /// paths replace can_log_path, view_path and run_log_path.
  std::function<StandOutputPaths(const Scenario&)> open_outputs;
};

/// The stand run's log header: controller "stand", files robot, world,
/// arm_driver and stand read from `options`' paths.
replay::LogHeader standLogHeader(const StandScenarioOptions& options);

/// Runs the scenario; the report carries ok, ticks, state_hash and metrics.
RunReport runStandScenario(const StandScenarioOptions& options);

}  // namespace locoman::sim
