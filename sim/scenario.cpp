#include "sim/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"

namespace locoman::sim {

SimPlant::SimPlant(const ScenarioFiles& files) : SimPlant(files, loadWorldConfig(files.world)) {}

SimPlant::SimPlant(const ScenarioFiles& files, const WorldConfig& world, ArmPlant* external_arm,
                   const PlantSensors* sensors)
    : model_(loadRobotConfig(files.robot, files.robot_overrides)), external_arm_(external_arm) {
  world_ = std::make_unique<World>(model_.config(), world);
  const ActuatorConfig& actuator = model_.config().arm.actuator;
  const std::string motor_path = motorModelPath(files.motor_dir, actuator.model);
  const MotorModel motor = loadMotorModel(motor_path);
  checkReplyLengthMatches(loadArmDriverConfig(files.arm_driver).reply_format, files.arm_driver, motor, motor_path);
  arm_ = std::make_unique<CanArmPlant>(motor, actuator, kStepSeconds);
  backend_ = std::make_unique<SimBackend>(*world_, external_arm_ ? *external_arm_ : static_cast<ArmPlant&>(*arm_));
  if (sensors) {
    sensor_model_ = std::make_unique<SensorModel>(sensors->profile, sensors->seed, world.door);
    backend_->setSensorModel(sensor_model_.get());
  }
}

PlantSnapshot SimPlant::snapshot() const {
  if (external_arm_) throw Error("sim plant: no snapshot with an external arm (its motor's state is outside)");
  PlantSnapshot s;
  s.world = world_->snapshot();
  s.arm = arm_->saveState();
  s.command = backend_->operatorCommand();
  if (sensor_model_) s.sensors = sensor_model_->state();
  return s;
}

void SimPlant::restore(const PlantSnapshot& s) {
  if (external_arm_) throw Error("sim plant: no restore with an external arm (its motor's state is outside)");
  if (s.sensors.has_value() != (sensor_model_ != nullptr))
    throw Error("sim plant: the snapshot's sensor models do not match the plant's");
  // Arm first: it validates fully before changing anything; undo it if the world refuses.
  const CanArmPlant::State arm_before = arm_->saveState();
  arm_->restoreState(s.arm);
  try {
    world_->restore(s.world);
  } catch (...) {
    arm_->restoreState(arm_before);
    throw;
  }
  backend_->setOperatorCommand(s.command);
  if (sensor_model_) sensor_model_->restore(*s.sensors);
}

std::string SimPlant::stateHash() const {
  const std::vector<std::uint8_t> bytes = encodeSnapshot(world_->snapshot());
  std::uint64_t h = kFnvOffsetBasis;
  fnv1a64(h, bytes.data(), bytes.size());
  if (!external_arm_) {
    const std::uint64_t arm = arm_->stateHash();
    fnv1a64(h, &arm, sizeof arm);
  }
  const OperatorCommand& cmd = backend_->operatorCommand();
  for (double v : {cmd.vx_mps, cmd.vy_mps, cmd.yaw_rate_radps, cmd.height_m})
    fnv1a64(h, &v, sizeof v);
  const std::uint8_t flags = static_cast<std::uint8_t>((cmd.stop ? 1 : 0) | (cmd.pause ? 2 : 0));
  fnv1a64(h, &flags, 1);
  if (sensor_model_) {
    const std::uint64_t sh = sensor_model_->stateHash();
    fnv1a64(h, &sh, sizeof sh);
  }
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void SimPlant::logCanTraffic(const std::string& path) {
  if (external_arm_) throw Error("sim plant: the external arm logs its own CAN traffic");
  can_log_ = std::make_unique<CandumpWriter>(path, kCanLogInterface);
  // The arm's bus runs kBusTicksPerTick bus ticks per 1 ms simulator tick.
  can_logger_ = std::make_unique<CandumpBusLogger>(
      *can_log_, static_cast<std::uint64_t>(std::llround(kStepSeconds * 1e6)) / CanArmPlant::kBusTicksPerTick);
  arm_->bus().setObserver(can_logger_.get());
}

Scenario::Scenario(const ScenarioDescription& d) : description_(d) {
  // One validated range for every run (core/tick.hpp): at least one tick, never unbounded.
  if (!(d.seconds >= kTickSeconds && d.seconds <= kMaxRunSeconds))
    throw Error("scenario: the run length must be in [" + std::to_string(kTickSeconds) + ", " +
                std::to_string(kMaxRunSeconds) + "] s");
  if (d.external_arm && !d.can_log_path.empty())
    throw Error("scenario: with an external arm plant, its own backend writes the CAN log (can_log_path must be empty)");
  plant_ = std::make_unique<SimPlant>(d.files, d.world ? *d.world : loadWorldConfig(d.files.world), d.external_arm,
                                      d.sensors ? &*d.sensors : nullptr);
  if (!d.can_log_path.empty()) plant_->logCanTraffic(d.can_log_path);
  const bool stand = d.controller == ScenarioController::kStand;
  loco_ = d.locomotion ? *d.locomotion : loadLocomotionConfig(d.locomotion_file);
  if (d.walking_gait) loco_.walking_gait = *d.walking_gait;
  mpc_ = d.mpc ? *d.mpc : (stand ? MpcConfig{} : loadMpcConfig(d.mpc_file));
  ScenarioStart start = d.start;
  if (start == ScenarioStart::kDefault) start = stand ? ScenarioStart::kCrouch : ScenarioStart::kNominalStance;
  if (stand || start == ScenarioStart::kCrouch) stand_config_ = loadStandConfig(d.stand_file);
  if (start == ScenarioStart::kCrouch) checkCrouchWithinLimits(stand_config_, plant_->model());
  arm_driver_ = loadArmDriverConfig(d.files.arm_driver);
  const RobotModel& model = plant_->model();
  if (!stand) checkStandHeightWithinReach(loco_, model);

  std::uint64_t from_tick = 0;
  double height_m = 0.0;
  if (stand) {
    auto c = std::make_unique<StandController>(model, stand_config_, arm_driver_);
    stand_ = c.get();
    from_tick = c->settleTicks() + c->standUpTicks() + static_cast<std::uint64_t>(std::llround(0.5 / kStepSeconds));
    height_m = stand_config_.height_m;
    controller_ = std::move(c);
  } else {
    if (d.controller == ScenarioController::kWalk) {
      auto c = std::make_unique<WalkController>(model, loco_, mpc_, &arm_driver_);
      walk_ = c.get();
      core_ = c.get();
      controller_ = std::move(c);
    } else if (d.controller == ScenarioController::kGoal) {
      auto c = std::make_unique<GoalController>(model, loco_, mpc_, &arm_driver_);
      goal_ = c.get();
      core_ = c.get();
      controller_ = std::move(c);
    } else {
      if (!d.make_controller) throw Error("scenario: a custom controller needs make_controller");
      std::unique_ptr<CoreController> c = d.make_controller(model, loco_, mpc_, &arm_driver_);
      if (!c) throw Error("scenario: make_controller returned no controller");
      core_ = c.get();
      controller_ = std::move(c);
    }
    from_tick = core_->walkStartTick() + static_cast<std::uint64_t>(std::llround(1.0 / loco_.tick_s));
    height_m = loco_.start.default_height_m;
  }

  // Start pose: at rest, the lowest foot just touching the ground.
  LegJointArray q0{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q = start == ScenarioStart::kCrouch ? crouchJoints(stand_config_, leg) : core_->standJoints(leg);
    for (int j = 0; j < kJointsPerLeg; ++j) q0[leg * kJointsPerLeg + j] = q[j];
  }
  if (stand && start == ScenarioStart::kNominalStance)
    throw Error("scenario: the stand controller starts from its crouch (start: crouch or default)");
  BasePose pose;
  pose.position_m = Vec3(d.start_x_m, d.start_y_m, plant_->world().groundTouchHeight(q0));
  pose.rpy_rad = Vec3(0.0, 0.0, d.start_yaw_rad);
  const double arm_q = d.arm_q_rad ? *d.arm_q_rad : (stand ? stand_config_.arm_q_rad : loco_.start.com_arm_q_rad);
  plant_->world().setInitialPose(pose, q0, arm_q);
  plant_->backend().setOperatorCommand(d.command);
  // The estimator starts where the run says the robot starts (a mission's robot_start), as an
  // operator would tell the robot; its height comes from the legs.
  const EstimationConfig est = loadEstimationConfig(d.estimation_file, d.estimation_overrides);
  const Vec3 start_xy(d.start_x_m, d.start_y_m, 0.0);
  if (stand_) stand_->configureEstimator(est, start_xy);
  if (core_) core_->configureEstimator(est, start_xy);

  metrics_ = std::make_unique<RunMetrics>(d.metrics_from_tick ? *d.metrics_from_tick : from_tick,
                                          d.metrics_height_m ? *d.metrics_height_m : height_m);
  options_.max_ticks = static_cast<std::uint64_t>(std::llround(d.seconds / kStepSeconds));
  options_.stop_flag = d.stop_flag;
  loop_ = std::make_unique<CycleLoop>(plant_->backend(), *controller_, options_);
  loop_->addObserver(metrics_.get());
  loop_->addObserver(&estimation_metrics_);
}

bool Scenario::runTicks(std::uint64_t n) {
  for (std::uint64_t i = 0; i < n; ++i)
    if (!loop_->stepOnce()) return false;
  return true;
}

void SimPlant::closeCanLog() {
  if (!can_log_) return;
  arm_->bus().setObserver(nullptr);
  try {
    can_log_->flush();
  } catch (const Error& e) {
    throw RunFailure(e.what());
  }
  can_logger_.reset();
  can_log_.reset();
}

}  // namespace locoman::sim
