#pragma once
/// @file
/// What a controller is built from, in one value: the configs (after the
/// `--set` overrides), the mission and its variant, the state estimator's
/// config and start, and their recorded form (the config texts and parameters
/// of a run log header). Built from files (a run command) or from a log header
/// (replay, the debugger, a what-if re-run), and written to a header. The run
/// commands and `replay` build their controllers from it through the same
/// functions (buildController, makeMissionController), so what ran and what
/// replays cannot drift.
///
/// Kinds and what their recorded form holds (header files / params):
///  - "stand": robot, stand, arm_driver; estimation;
///  - "walk": robot, locomotion, mpc, arm_driver (stand when it starts crouched); param gait (optional); estimation;
///  - "mission": mission, world and phase_defaults (the mission's sources), robot, locomotion, mpc,
///    arm_driver, planner, pose, mission_controller; param controller (the variant); estimation.
/// "estimation": file estimation, param estimation_start_m = "x y" (a log without them: the defaults).
/// The sensor profile (file sensors, params sensors and sensor_seed) is recorded by the run
/// command (the simulator's, not the controller's: replay needs none of it, the readings are logged).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/config/config_node.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/estimation/estimation_config.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/manipulation/mission_controller.hpp"
#include "locoman/manipulation/mission_controller_config.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/planner/object_planner.hpp"
#include "locoman/pose/pose_config.hpp"
#include "locoman/replay/controller_registry.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "locoman/runtime/stand_controller.hpp"

namespace locoman::replay {

/// The files `run MISSION.yaml` reads besides those the mission names (defaults: the shipped configs).
struct MissionSetupFiles {
  std::string mission;
  std::string planner = "config/controller/planner.yaml";
  std::string pose = "config/controller/pose.yaml";
  std::string mission_controller = "config/controller/mission_controller.yaml";
  std::string estimation = "config/controller/estimation.yaml";
  /// The variant's name (locomanip, baseline, fixed_force); empty: locomanip when the mission has an
  /// object or a door, baseline otherwise.
  std::string variant;
  /// Every `--set` (those under sensors.* are the run command's, ignored here).
  std::vector<ConfigOverride> overrides;
};

struct ControllerSetup {
  std::string kind;  ///< "stand", "walk", "mission"
  RobotConfig robot;
  ArmDriverConfig arm_driver;
  LocomotionConfig locomotion;           ///< walk, mission
  MpcConfig mpc;                         ///< walk, mission
  std::optional<StandConfig> stand;      ///< stand
  // mission
  Mission mission;
  MissionVariant variant = MissionVariant::kLocoManip;
  PlannerConfig planner;
  PoseConfig pose;
  MissionControllerConfig mission_controller;
  /// The state estimator's config and the start position it is told; none: the controller's defaults.
  std::optional<EstimationConfig> estimation;
  Vec3 estimation_start_m = Vec3::Zero();
  /// The overrides of the run's configs besides the mission's (mission files: planner.*, pose.*,
  /// mission_controller.*, estimation.*, robot.*, locomotion.*, mpc.*), as given.
  std::vector<ConfigOverride> overrides;

  /// The recorded form: kind, params and config texts as a header holds them (no build id, no command line).
  LogHeader recorded;

  /// Writes the kind, the params and the config texts into `header` (after what it already holds).
  void writeTo(LogHeader& header) const;
};

/// The setup a log header records. Throws Error naming the header's text (file:line:key) or the missing role.
ControllerSetup setupFromHeader(const LogHeader& header);

/// `run`'s setup: the mission (checked against the configs it runs with) and every config it names, with the
/// overrides. Throws Error (bad input: nothing ran) naming the file.
ControllerSetup missionSetupFromFiles(const MissionSetupFiles& files);

/// Records the state estimator's file (with `--set estimation.*`) and the start it is told in `setup`
/// (file "estimation", param "estimation_start_m"), as setupFromHeader reads them back.
void recordEstimation(ControllerSetup& setup, const std::string& path, const std::vector<ConfigOverride>& overrides,
                      double start_x_m, double start_y_m);
/// The same into a header directly (the commands that do not build their header from a setup yet).
void recordEstimation(LogHeader& header, const std::string& path, const std::vector<ConfigOverride>& overrides,
                      double start_x_m, double start_y_m);

/// The mission controller of a "mission" setup on `model` (a model of setup.robot); `setup` and `model`
/// must outlive it. Its estimator is left to the caller (buildController; a scenario configures its own).
std::unique_ptr<MissionController> makeMissionController(const ControllerSetup& setup, const RobotModel& model);

/// The controller of any kind, owning what it refers to (a copy of the setup, the robot model).
BuiltController buildController(const ControllerSetup& setup);

}  // namespace locoman::replay
