#pragma once
/// @file
/// The one scenario builder: a simulated run = the plant (ODE world + the
/// arm's simulated motor behind the virtual CAN bus) + a controller + the
/// RunMetrics observer + a CycleLoop, built from files, overrides and a start
/// pose (ScenarioDescription -> Scenario). The `stand` and `walk` commands and
/// the simulation tests all build their runs here.

#include <functional>
#include <csignal>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "locoman/arm/motor_model.hpp"
#include "locoman/config/config_node.hpp"
#include "locoman/can/candump.hpp"
#include "locoman/can/candump_bus_logger.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/runtime/controller.hpp"
#include "locoman/runtime/core_controller.hpp"
#include "locoman/runtime/cycle_loop.hpp"
#include "locoman/runtime/estimation_metrics.hpp"
#include "locoman/runtime/run_metrics.hpp"
#include "locoman/runtime/stand_controller.hpp"
#include "locoman/estimation/estimation_config.hpp"
#include "locoman/runtime/walk_controller.hpp"
#include "sim/can_arm_plant.hpp"
#include "sim/sensors/sensor_model.hpp"
#include "sim/sensors/sensor_profile.hpp"
#include "sim/sim_backend.hpp"
#include "sim/world.hpp"

namespace locoman::sim {

/// Files a simulated run reads (defaults are the shipped configs).
struct ScenarioFiles {
  std::string robot = "config/robot/aliengo.yaml";
  std::string world = "config/world/default.yaml";
  std::string arm_driver = "config/arm/driver.yaml";
  std::string motor_dir = "config/arm/motors";
  std::vector<ConfigOverride> robot_overrides;  ///< `--set robot.*` applied to the robot file
};

/// The whole plant's state: restore() + continue is bit-identical to an
/// uninterrupted run (given the controller's state at the same tick, e.g. a
/// copy of a StandController).
struct PlantSnapshot {
  Snapshot world;              ///< ODE bodies, torques, contacts, ... (World::snapshot)
  CanArmPlant::State arm;      ///< virtual bus, simulated motor, plant counters
  OperatorCommand command;     ///< SimBackend::operatorCommand()
  std::optional<SensorModelState> sensors;  ///< the sensor models (biases, delay lines, generators), if any
};

/// The sensor models of a plant: a profile (config/sensors/*.yaml) and the seed of their random streams.
struct PlantSensors {
  SensorProfile profile;
  std::uint64_t seed = 1;
};

/// The simulated robot and world with the arm motor on the virtual CAN bus.
class SimPlant {
 public:
  explicit SimPlant(const ScenarioFiles& files);
  /// Same with the world given (a mission's inline world) instead of files.world.
  /// With `external_arm` (not owned) the arm joint is that plant (a motor on a
  /// real bus, hil::SocketCanArmPlant) instead of the simulated motor on the
  /// virtual bus; then snapshot() / restore() / logCanTraffic() are unavailable
  /// (the motor's state is outside) and stateHash() covers the world and the
  /// operator command only.
  /// `sensors` (may be null): the readings pass through these sensor models; null: ideal readings.
  SimPlant(const ScenarioFiles& files, const WorldConfig& world, ArmPlant* external_arm = nullptr,
           const PlantSensors* sensors = nullptr);
  bool externalArm() const { return external_arm_ != nullptr; }
  const RobotModel& model() const { return model_; }
  World& world() { return *world_; }
  CanArmPlant& arm() { return *arm_; }
  SimBackend& backend() { return *backend_; }

  /// Captures world, arm plant and the backend's operator command at a cycle
  /// boundary (between a write() and the next read()). The backend's other
  /// members (last tick, last leg torques) are rewritten by the next read() /
  /// write() before anything uses them, so they are not part of it. Allocates.
  PlantSnapshot snapshot() const;
  /// Restores a snapshot taken from a plant built from the same files; resume
  /// with a CycleLoop whose first_tick is snapshot.world.tick.
  void restore(const PlantSnapshot& snapshot);
  /// FNV-1a 64 over the world's snapshot bytes, the arm plant's state and the
  /// operator command, 16 hex digits (World::stateHash covers the world only).
  std::string stateHash() const;

  /// Writes every frame on the arm's virtual bus to a candump log at `path`
  /// (interface name kCanLogInterface, time stamps from the bus tick, so the
  /// same run writes the same bytes). Replay onto a real bus with
  /// `canplayer vcan0=simcan0 -I can.log`. Call before the run.
  void logCanTraffic(const std::string& path);
  static constexpr const char* kCanLogInterface = "simcan0";
  /// Flushes and closes the CAN log (before the output folder is committed);
  /// throws RunFailure if it could not be written. No-op without a log.
  void closeCanLog();

 private:
  RobotModel model_;
  std::unique_ptr<World> world_;
  std::unique_ptr<CanArmPlant> arm_;
  ArmPlant* external_arm_ = nullptr;
  std::unique_ptr<SimBackend> backend_;
  std::unique_ptr<SensorModel> sensor_model_;
  std::unique_ptr<CandumpWriter> can_log_;
  std::unique_ptr<CandumpBusLogger> can_logger_;
};

/// Which controller a scenario runs.
enum class ScenarioController {
  kStand,  ///< StandController: crouch, joint-PD stand-up, hold (config/controller/stand.yaml)
  kWalk,   ///< WalkController: the goal from the operator command (baseline MPC)
  kGoal,   ///< GoalController: a LocomotionGoal the caller sets (scenario.goalController())
  kCustom, ///< a CoreController from ScenarioDescription::make_controller (e.g. the mission controller)
};

/// Builds the controller of a kCustom scenario from the loaded configs (the
/// arm driver config is always given: the arm runs over CAN).
using CoreControllerFactory = std::function<std::unique_ptr<CoreController>(
    const RobotModel& model, const LocomotionConfig& loco, const MpcConfig& mpc, const ArmDriverConfig* arm_driver)>;

/// How the robot starts (at rest, feet just touching the ground).
enum class ScenarioStart {
  kDefault,         ///< the controller's own: kCrouch for kStand, kNominalStance otherwise
  kNominalStance,   ///< the locomotion core's nominal stance at the configured height
  kCrouch,          ///< the stand configuration's crouch
};

/// A simulated run: files, overrides and start pose.
struct ScenarioDescription {
  ScenarioFiles files;
  /// The world, when given (a mission's world), instead of files.world.
  std::optional<WorldConfig> world;
  std::string locomotion_file = "config/controller/locomotion.yaml";
  std::string mpc_file = "config/controller/mpc.yaml";
  std::string stand_file = "config/controller/stand.yaml";
  /// The controller's state estimator (config/controller/estimation.yaml), with `--set estimation.*`.
  std::string estimation_file = "config/controller/estimation.yaml";
  std::vector<ConfigOverride> estimation_overrides;
  ScenarioController controller = ScenarioController::kWalk;
  CoreControllerFactory make_controller;   ///< kCustom only
  /// Overrides: used instead of the files when set.
  std::optional<LocomotionConfig> locomotion;
  std::optional<MpcConfig> mpc;
  std::optional<GaitType> walking_gait;   ///< replaces locomotion.walking_gait
  /// Start pose: base x, y, yaw in the world; the arm angle (unset: the stand
  /// config's arm.q_rad for kStand, the locomotion start.com_arm_q_rad otherwise).
  ScenarioStart start = ScenarioStart::kDefault;
  double start_x_m = 0.0;
  double start_y_m = 0.0;
  double start_yaw_rad = 0.0;
  std::optional<double> arm_q_rad;
  /// Operator command the backend puts into every CycleInput.
  OperatorCommand command;
  /// The sensor models (profile and seed); none: ideal readings (the world's truth as it is).
  std::optional<PlantSensors> sensors;
  /// Run length (LoopOptions::max_ticks = seconds / 1 ms); must be > 0.
  double seconds = 10.0;
  /// RunMetrics window start (unset: kStand: settle + stand-up + 0.5 s;
  /// otherwise the goal phase + 1 s, after the command ramp) and height target
  /// (unset: the stand height / start.default_height_m).
  std::optional<std::uint64_t> metrics_from_tick;
  std::optional<double> metrics_height_m;
  /// When set, the arm's CAN traffic is written here as a candump log.
  std::string can_log_path;
  /// When set (not owned), the arm joint is this plant instead of the simulated
  /// motor (SimPlant's external_arm; `run --arm-bus socketcan:IFACE`). The
  /// plant logs its own traffic: can_log_path must then be empty.
  ArmPlant* external_arm = nullptr;
  /// Ends the run early when non-zero (a signal handler's flag; LoopOptions::stop_flag).
  const volatile std::sig_atomic_t* stop_flag = nullptr;
};

/// A built run: plant + controller + metrics observer + loop, ready to run.
/// The arm is always driven over CAN (arm driver -> virtual bus -> SimMotor).
class Scenario {
 public:
  /// Loads every file, builds the plant and the controller, places the robot
  /// and sets the operator command. Throws Error naming the bad file / value.
  explicit Scenario(const ScenarioDescription& description);
  Scenario(const Scenario&) = delete;
  Scenario& operator=(const Scenario&) = delete;

  const ScenarioDescription& description() const { return description_; }
  SimPlant& plant() { return *plant_; }
  World& world() { return plant_->world(); }
  const RobotModel& model() const { return plant_->model(); }
  Controller& controller() { return *controller_; }
  /// The controller by kind (null when it is another kind).
  StandController* standController() { return stand_; }
  CoreController* coreController() { return core_; }
  WalkController* walkController() { return walk_; }
  GoalController* goalController() { return goal_; }
  RunMetrics& metrics() { return *metrics_; }
  /// The controller's estimate against the truth (summary.json "estimation").
  const EstimationMetrics& estimationMetrics() const { return estimation_metrics_; }
  /// The loop (observers: the metrics; add more before running).
  CycleLoop& loop() { return *loop_; }
  const LoopOptions& loopOptions() const { return options_; }
  std::uint64_t ticks() const { return options_.max_ticks; }
  const LocomotionConfig& locomotionConfig() const { return loco_; }
  const MpcConfig& mpcConfig() const { return mpc_; }
  const StandConfig& standConfig() const { return stand_config_; }

  /// Runs to the end (loop().run()).
  LoopStats run() { return loop_->run(); }
  /// Runs `n` more cycles; false if the backend ended.
  bool runTicks(std::uint64_t n);

 private:
  ScenarioDescription description_;
  std::unique_ptr<SimPlant> plant_;
  LocomotionConfig loco_;
  MpcConfig mpc_;
  StandConfig stand_config_;
  ArmDriverConfig arm_driver_;
  std::unique_ptr<Controller> controller_;
  StandController* stand_ = nullptr;
  CoreController* core_ = nullptr;
  WalkController* walk_ = nullptr;
  GoalController* goal_ = nullptr;
  std::unique_ptr<RunMetrics> metrics_;
  EstimationMetrics estimation_metrics_;
  LoopOptions options_;
  std::unique_ptr<CycleLoop> loop_;
};

}  // namespace locoman::sim
